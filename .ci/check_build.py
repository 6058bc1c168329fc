"""CI check of the installed vavlab, run with the venv's python outside any import of the sources.

--compiled          every per-step module runs compiled and the self-check passed (no fallback)
--digest FILE       the digest of the generated C: written to FILE if absent, else compared with it
                    (a second build of the same commit in a fuller environment must be the same)
--study DIR         a finished ``vavlab reproduce`` folder: report written, July KPIs of A2006 and
                    G36 equal to the goldens of tests/env/golden_july.py
--study-written DIR a finished ``vavlab reproduce`` folder with its report (any period)
--runs DIR [DIR...] finished ``vavlab simulate`` folders (kpis.json, timeseries.parquet, metadata)

Exit code 1 with one line per failure.
"""

from __future__ import annotations

import argparse
import json
import math
import runpy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _golden_failures(study: Path) -> list[str]:
    golden = runpy.run_path(str(ROOT / "tests" / "env" / "golden_july.py"))
    out = []
    for name, pinned in golden["JULY_KPIS"].items():
        path = study / name / "kpis.json"
        if not path.is_file():
            out.append(f"{path}: missing")
            continue
        kpis = json.loads(path.read_text())
        for key, want in pinned.items():
            got = kpis.get(key)
            tol = max(golden["REL_TOL"] * abs(want), golden["ABS_TOL"].get(key, 0.0))
            if not isinstance(got, int | float) or not math.isclose(got, want, rel_tol=0.0, abs_tol=tol):
                out.append(f"{name} {key}: {got} against the golden {want} (±{tol:g})")
            else:
                print(f"{name} {key}: {got:.6g} (golden {want})")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--compiled", action="store_true")
    ap.add_argument("--digest", type=Path)
    ap.add_argument("--study", type=Path)
    ap.add_argument("--study-written", type=Path)
    ap.add_argument("--runs", type=Path, nargs="*", default=[])
    args = ap.parse_args()

    import vavlab

    failures: list[str] = []
    print("vavlab", vavlab.__version__, "from", Path(vavlab.__file__).parent, "-", vavlab.build_summary())
    if args.compiled and vavlab.compiled_modules() != vavlab.COMPILED_MODULES:
        failures.append(f"the compiled modules are not in use: {vavlab.build_summary()}")
    if args.digest is not None:
        info = vavlab.build_info()
        digest = str(info.get("generated_c_sha256", ""))
        print("build:", json.dumps(info, sort_keys=True))
        if not digest:
            failures.append("no _build_info.json in the installed package (not a compiled build)")
        elif args.digest.is_file():
            first = args.digest.read_text().strip()
            if first != digest:
                failures.append(f"the generated C differs between two builds of one commit: {first} then {digest}")
            else:
                print("generated C identical to the first build:", digest)
        else:
            args.digest.parent.mkdir(parents=True, exist_ok=True)
            args.digest.write_text(digest + "\n")
    for study in (args.study, args.study_written):
        for name in ("report.md", "report.html") if study is not None else ():
            if not (study / name).is_file() or (study / name).stat().st_size == 0:
                failures.append(f"{study / name}: not written")
    if args.study is not None:
        failures += _golden_failures(args.study)
    for run in args.runs:
        for name in ("kpis.json", "timeseries.parquet", "metadata.json"):
            if not (run / name).is_file():
                failures.append(f"{run / name}: not written")
        if (run / "kpis.json").is_file():
            kpis = json.loads((run / "kpis.json").read_text())
            energy = kpis.get("energy_total_kWh")
            if not isinstance(energy, int | float) or not energy > 0:
                failures.append(f"{run}: energy_total_kWh {energy}")
            else:
                print(f"{run.name}: {energy:.3f} kWh")
    for line in failures:
        print("FAIL:", line, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
