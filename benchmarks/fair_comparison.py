"""The July comparison of the rule rows under the default physics, beside a previous release.

Usage::

    PYTHONPATH=src python benchmarks/fair_comparison.py [--start 07-01] [--end 07-31]
        [--weather EPW] [--rows a2006 g36 reference reference+0.7K] [--previous DIR]
        [--jobs 2] [--out DIR]

Runs each row (a controller name as ``vavlab simulate --controller`` takes it, or
``search=PARAMS.json`` / ``drl=MODEL.zip`` for the tuned rule and a trained model) with
:func:`vavlab.run` on the generated small office and prints one Markdown table row per
controller: total electric energy [kWh] and its change against G36 of the same run, occupied
ZAT violation [°C·h], BOPTEST tdis [K·h/zone], the share of occupied time below the 62.1
ventilation requirement and the deficit [m³], the share of chiller-on time outside the chiller
curves' data, and the economizer high limit that applied. ``--previous DIR`` adds the rows of
an earlier release's study folder (``DIR/<row>/kpis.json``, e.g. a ``vavlab reproduce`` output)
for the same names, marked "previous". The table is also written to ``--out``/fair.md and
every run's KPIs to ``--out``/fair.json.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from pathlib import Path
from typing import Any

from vavlab.parallel.engine import run_jobs
from vavlab.spec import RunSpec

KEYS = (
    "energy_total_kWh",
    "zat_violation_degC",
    "tdis_Kh_per_zone",
    "ventilation_deficit_share",
    "ventilation_deficit_m3",
    "chiller_outside_data_share",
    "chiller_chw_outside_data_share",
    "chiller_condenser_outside_data_share",
)
HEADER = (
    "| row | energy [kWh] | vs G36 | ZAT viol. [°C·h] | tdis [K·h/zone] | below 62.1 req. [%] | "
    "OA deficit [m³] | chiller outside data: any / CHW / condenser air [%] | economizer high limit |\n"
    "|---|---|---|---|---|---|---|---|---|"
)


def _controller(row: str) -> tuple[str, dict[str, Any]]:
    """The controller name and options of a row spelt ``name`` or ``name=PATH``."""
    if "=" in row:
        name, path = row.split("=", 1)
        key = {"search": "params", "drl": "model", "rules": "rules"}[name]
        return name, {key: path}
    return row, {}


def run_row(row: str, spec: dict[str, Any]) -> dict[str, Any]:
    """KPIs of one row (a job of the engine: plain arguments, a plain result)."""
    import vavlab

    name, options = _controller(row)
    res = vavlab.run(name, RunSpec(**spec), **options)
    k = {key: res.kpis.get(key, math.nan) for key in KEYS}
    k["economizer_high_limit"] = res.kpis.get("economizer_high_limit", res.metadata.get("economizer_high_limit", "-"))
    return k


def _pct(x: float) -> str:
    return "-" if not isinstance(x, float) or math.isnan(x) else f"{100 * x:.1f}"


def _num(x: Any, fmt: str) -> str:
    return "-" if not isinstance(x, int | float) or math.isnan(float(x)) else format(float(x), fmt)


def table_row(label: str, k: dict[str, Any], g36_kwh: float) -> str:
    e = float(k.get("energy_total_kWh", math.nan))
    rel = (e / g36_kwh - 1.0) if g36_kwh and not math.isnan(g36_kwh) else math.nan
    return (
        f"| {label} | {_num(e, '.1f')} | {_num(100 * rel, '+.1f')} % | {_num(k.get('zat_violation_degC'), '.2f')} | "
        f"{_num(k.get('tdis_Kh_per_zone'), '.3f')} | {_pct(k.get('ventilation_deficit_share', math.nan))} | "
        f"{_num(k.get('ventilation_deficit_m3'), '.0f')} | {_pct(k.get('chiller_outside_data_share', math.nan))} / "
        f"{_pct(k.get('chiller_chw_outside_data_share', math.nan))} / "
        f"{_pct(k.get('chiller_condenser_outside_data_share', math.nan))} | "
        f"{k.get('economizer_high_limit', '-')} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", default="07-01")
    parser.add_argument("--end", default="07-31")
    parser.add_argument("--weather", default=None)
    parser.add_argument("--rows", nargs="+", default=["a2006", "g36", "reference", "reference+0.7K"])
    parser.add_argument("--previous", type=Path, default=None, help="an earlier release's study folder")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="vavlab-fair-"))
    out.mkdir(parents=True, exist_ok=True)
    spec = {"start": args.start, "end": args.end}
    if args.weather:
        spec["weather"] = args.weather
    rows = list(dict.fromkeys(["g36", *args.rows]))
    results = run_jobs(run_row, [(r, spec) for r in rows], jobs=args.jobs)
    kpis = dict(zip(rows, results))
    lines = [f"period {args.start}..{args.end}, weather {args.weather or 'default'}", "", HEADER]
    g36 = float(kpis["g36"]["energy_total_kWh"])
    for r in rows:
        lines.append(table_row(r, kpis[r], g36))
    if args.previous is not None:
        prev: dict[str, dict[str, Any]] = {}
        for r in rows:
            p = args.previous / _controller(r)[0] / "kpis.json"
            if p.is_file():
                prev[r] = json.loads(p.read_text(encoding="utf-8"))
        g36_prev = float(prev.get("g36", {}).get("energy_total_kWh", math.nan))
        for r, k in prev.items():
            lines.append(table_row(f"{r} (previous)", k, g36_prev))
    text = "\n".join(lines) + "\n"
    print(text, flush=True)
    (out / "fair.md").write_text(text, encoding="utf-8")
    (out / "fair.json").write_text(json.dumps({"spec": spec, "kpis": kpis}, indent=1, default=str), encoding="utf-8")


if __name__ == "__main__":
    main()
