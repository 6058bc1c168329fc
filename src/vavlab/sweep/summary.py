"""Summary of a sweep: one row per trial, statistics per group of seeds, a Markdown table.

Files (written atomically):

- ``trials.parquet``: per trial its axes, status (done / failed / not run), error, KPIs,
  wall time and worker process id;
- ``summary.parquet``: per group (every axis but the seed) and KPI: trials done ``n``,
  ``n_failed``, ``median``, ``min``, ``max`` and, where ``n >= 5``, ``ci_low``/``ci_high``: a
  95 % percentile-bootstrap confidence interval of the median (:func:`scipy.stats.bootstrap`,
  9 999 resamples, fixed seed, so the same results give the same file);
- ``summary.md``: the groups with median [min–max] (CI) of the main KPIs, and the failures.

``summary.parquet`` and ``summary.md`` hold results only (no wall times, no paths), so a
resumed sweep writes the same bytes as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.io import layout
from vavlab.io.results import write_parquet_atomic, write_text_atomic
from vavlab.kpi.spread import CONFIDENCE, MIN_SEEDS_FOR_CI, N_RESAMPLES, median_ci
from vavlab.sweep.spec import GROUP_COLUMNS, Trial
from vavlab.sweep.trial import completed, failure

#: KPIs aggregated (names of vavlab.kpi), with their Markdown headers.
KPIS = {
    "energy_total_kWh": "total [kWh]",
    "energy_fan_kWh": "fan [kWh]",
    "energy_chiller_kWh": "chiller [kWh]",
    "zat_violation_degC": "ZAT violation [°C·h]",
    "zat_violation_operating_degC": "ZAT violation 06–19 h [°C·h]",
    "tdis_Kh_per_zone": "tdis [K·h/zone]",
}
#: KPIs shown in summary.md.
MD_KPIS = ("energy_total_kWh", "energy_fan_kWh", "energy_chiller_kWh", "zat_violation_degC")


def trial_table(trials: Sequence[Trial], folders: Sequence[Path]) -> pd.DataFrame:
    """One row per trial: axes, status, error, KPIs, wall time, worker pid."""
    rows: list[dict[str, Any]] = []
    for trial, folder in zip(trials, folders):
        row: dict[str, Any] = {
            "trial_id": trial.trial_id,
            **dict(zip(GROUP_COLUMNS, trial.group())),
            "seed": trial.seed,
            "status": "not run",
            "error": None,
        }
        done = completed(trial, folder)
        failed = failure(folder) if done is None else None
        if done is not None:
            summary = done.get("summary") or {}
            row.update(status="done", wall_time_s=float(done.get("wall_time_s", np.nan)), pid=summary.get("pid"))
            row.update({k: summary.get("kpis", {}).get(k, np.nan) for k in KPIS})
        elif failed is not None:
            row.update(
                status="failed",
                error=str(failed.get("error")),
                wall_time_s=failed.get("wall_time_s"),
                pid=failed.get("pid"),
            )
        rows.append(row)
    frame = pd.DataFrame(rows)
    for col in ("wall_time_s", *KPIS):
        if col not in frame:
            frame[col] = np.nan
        frame[col] = frame[col].astype(float)
    if "pid" not in frame:
        frame["pid"] = None
    frame["pid"] = frame["pid"].astype("Int64")
    return frame


def aggregate(table: pd.DataFrame) -> pd.DataFrame:
    """Per group (every axis but the seed) and KPI: n, n_failed, median, min, max, ci_low, ci_high."""
    rows = []
    for key, group in table.groupby(list(GROUP_COLUMNS), sort=False, dropna=False):
        ok = group[group["status"] == "done"]
        n_failed = int((group["status"] == "failed").sum())
        for kpi in KPIS:
            vals = ok[kpi].dropna().to_numpy(dtype=float)
            lo, hi = median_ci(vals)
            rows.append(
                {
                    **dict(zip(GROUP_COLUMNS, key)),
                    "kpi": kpi,
                    "n": int(vals.size),
                    "n_failed": n_failed,
                    "n_trials": len(group),
                    "seeds": ",".join(str(s) for s in sorted(group["seed"])),
                    "median": float(np.median(vals)) if vals.size else np.nan,
                    "min": float(vals.min()) if vals.size else np.nan,
                    "max": float(vals.max()) if vals.size else np.nan,
                    "ci_low": lo,
                    "ci_high": hi,
                }
            )
    return pd.DataFrame(rows)


def _cell(rec: pd.Series) -> str:
    if rec["n"] == 0:
        return "–"
    text = f"{rec['median']:.2f}"
    if rec["n"] > 1:
        text += f" [{rec['min']:.2f}–{rec['max']:.2f}]"
    if np.isfinite(rec["ci_low"]):
        text += f" (CI {rec['ci_low']:.2f}–{rec['ci_high']:.2f})"
    return text


def markdown(name: str, table: pd.DataFrame, stats: pd.DataFrame) -> str:
    """summary.md: counts, one row per group, the failed trials."""
    counts = table["status"].value_counts()
    lines = [
        f"# Sweep: {name}",
        "",
        (
            f"{len(table)} trials: {int(counts.get('done', 0))} done, {int(counts.get('failed', 0))} failed, "
            f"{int(counts.get('not run', 0))} not run."
        ),
        "",
        (
            f"Each cell: median over seeds [min–max] and, where a group has ≥ {MIN_SEEDS_FOR_CI} seeds, "
            f"the {CONFIDENCE:.0%} percentile-bootstrap CI of the median ({N_RESAMPLES} resamples)."
        ),
        "",
    ]
    header = [*GROUP_COLUMNS, "seeds done", *(KPIS[k] for k in MD_KPIS)]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, group in stats.groupby(list(GROUP_COLUMNS), sort=False, dropna=False):
        by_kpi = group.set_index("kpi")
        first = by_kpi.iloc[0]
        done = f"{first['n']}/{first['n_trials']}"
        lines.append("| " + " | ".join([*map(str, key), done, *(_cell(by_kpi.loc[k]) for k in MD_KPIS)]) + " |")
    bad = table[table["status"] == "failed"]
    if len(bad):
        lines += ["", "## Failed trials", "", "| trial | error |", "|---|---|"]
        for rec in bad.itertuples():
            error = str(rec.error).replace("|", "\\|").replace("\n", " ")
            lines.append(f"| {rec.trial_id} | {error} |")
    missing = table[table["status"] == "not run"]
    if len(missing):
        lines += ["", "## Not run", ""] + [f"- {t}" for t in missing["trial_id"]]
    return "\n".join(lines) + "\n"


def write_summary(
    out_dir: str | Path, name: str, trials: Sequence[Trial], folders: Sequence[Path]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Write trials.parquet, summary.parquet and summary.md into ``out_dir``; returns (trials, stats)."""
    out = Path(out_dir)
    table = trial_table(trials, folders)
    stats = aggregate(table)
    write_parquet_atomic(out / layout.SWEEP_TABLE, table)
    write_parquet_atomic(out / layout.SUMMARY_TABLE, stats)
    write_text_atomic(out / layout.SUMMARY_MD, markdown(name, table, stats))
    return table, stats
