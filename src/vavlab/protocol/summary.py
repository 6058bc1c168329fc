"""The protocol's tables: one row per trial, the statistics per controller row and period, Markdown.

Files (written atomically, results only: no wall times or paths in ``summary.*``, so a resumed
protocol writes the same summary as an uninterrupted one):

- ``protocol.parquet``: per trial its kind, row, period, seed, checkpoint, status (done /
  failed / not run), error, KPIs (humidity included), the paired daily energy difference against
  G36 on the same period (deployments and baselines), ``selected`` (validation trials of the chosen checkpoint);
- ``summary.parquet``: per row (preset, its rules row ``<preset>/rules`` right after it, or
  baseline) and period (``validation``: the selected checkpoints' validation runs, none for a
  rules row; then every test period) the statistics of :func:`period_statistics`;
- ``cells.parquet``, ``cells.csv``: per test cell (:mod:`vavlab.protocol.cells`), row and seed the
  energy, cost, comfort and the change against G36 on the same cell; ``cells.png`` the heat map of
  that change, rows × cells;
- ``summary.md``: energy and comfort per row and period, humidity, the paired daily differences and
  the G36 → search gap captured, the change against G36 per cell (median and worst cell), the
  rules rows against their model (:mod:`vavlab.protocol.rules`), every seed, the failures.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from vavlab.io import layout
from vavlab.io.results import atomic_path, write_csv_atomic, write_parquet_atomic, write_text_atomic
from vavlab.kpi.comfort import ComfortBounds
from vavlab.kpi.metrics import HUMIDITY_KPIS
from vavlab.kpi.spread import CONFIDENCE, N_RESAMPLES
from vavlab.protocol.cells import (
    LEARNED_KINDS,
    cell_markdown,
    cell_statistics,
    cell_table,
    heatmap_matrix,
    plot_cell_heatmap,
    row_statistics,
)
from vavlab.protocol.rules import rules_markdown, rules_vs_model
from vavlab.protocol.stats import (
    MIN_VALUES_FOR_CI,
    gap_captured,
    paired_daily_difference,
    seed_statistics,
)
from vavlab.protocol.trials import ProtocolTrial, completed, failure
from vavlab.spec import RunSpec

if TYPE_CHECKING:
    from vavlab.protocol.run import _Plan

# HUMIDITY_KPIS (vavlab.kpi.metrics.humidity_kpis: occupied zone RH mean and maximum [%], hours
# above 60 % RH [h/zone]) are in every trial row; their median over the seeds is in summary.parquet
# as ``<name>_median`` (humidity reported beside every row).
#: KPIs of every trial row (vavlab.kpi names; NaN where a trial's KPIs lack one, e.g. an older run).
KPIS = (
    "energy_total_kWh",
    "energy_fan_kWh",
    "energy_chiller_kWh",
    "zat_violation_degC",
    "zat_violation_operating_degC",
    "tdis_Kh_per_zone",
    "ventilation_deficit_share",
    *HUMIDITY_KPIS,
    "cost_total",
)
#: Short names of the KPIs with statistics in summary.parquet.
STAT_KPIS = {"energy": "energy_total_kWh", "zat": "zat_violation_degC", "tdis": "tdis_Kh_per_zone"}

_NAN = float("nan")


def trial_table(
    trials: Sequence[ProtocolTrial],
    blocked: Sequence[tuple[ProtocolTrial, str]],
    selection: Mapping[str, Any],
    trials_dir: Path,
) -> tuple[pd.DataFrame, dict[str, dict[str, float]]]:
    """protocol.parquet without the paired columns, and the daily energy of each done trial (by id)."""
    rows: list[dict[str, Any]] = []
    daily: dict[str, dict[str, float]] = {}
    chosen = {(s.get("train_trial"), s.get("checkpoint")) for s in selection.values()}
    entries = [(t, None) for t in trials] + [(t, why) for t, why in blocked]
    for trial, why in entries:
        row: dict[str, Any] = {
            "trial_id": trial.trial_id,
            "kind": trial.kind,
            "row": trial.row,
            "period": trial.period,
            "start": trial.spec.start,
            "end": trial.spec.end,
            "weather": Path(trial.spec.weather).stem if trial.spec.weather else "default",
            "building": Path(trial.spec.building).stem if trial.spec.building else "default",
            "seed": trial.seed,
            "checkpoint": trial.checkpoint,
            "selected": trial.kind == "validation" and (trial.source, trial.checkpoint) in chosen,
            "status": "not run",
            "error": why,
            "wall_time_s": _NAN,
        }
        folder = trials_dir / trial.trial_id
        done = completed(trial, folder) if why is None else None
        failed = failure(folder) if why is None and done is None else None
        if done is not None:
            summary = done.get("summary") or {}
            row.update(status="done", wall_time_s=float(done.get("wall_time_s", _NAN)))
            row.update({k: float(summary.get("kpis", {}).get(k, _NAN)) for k in KPIS})
            if "daily_energy_kWh" in summary:
                daily[trial.trial_id] = {str(k): float(v) for k, v in summary["daily_energy_kWh"].items()}
        elif failed is not None:
            row.update(status="failed", error=str(failed.get("error")), wall_time_s=failed.get("wall_time_s", _NAN))
        rows.append(row)
    frame = pd.DataFrame(rows)
    for col in ("wall_time_s", *KPIS):
        if col not in frame:
            frame[col] = _NAN
        frame[col] = frame[col].astype(float)
    for col in ("seed", "checkpoint"):
        frame[col] = frame[col].astype("Int64")
    return frame, daily


def _reference_row(table: pd.DataFrame, row: str, period: str) -> pd.Series | None:
    ref = table[(table["kind"] == "baseline") & (table["row"] == row) & (table["period"] == period)]
    ref = ref[ref["status"] == "done"]
    return None if ref.empty else ref.iloc[0]


def add_paired(table: pd.DataFrame, daily: Mapping[str, Mapping[str, float]], reference: str) -> pd.DataFrame:
    """Columns ``daily_diff_vs_<ref>_kWh`` (mean over days of this run − the reference's), CI, ``n_days``."""
    col = f"daily_diff_vs_{reference}_kWh"
    out = table.copy()
    for c in (col, f"{col}_ci_low", f"{col}_ci_high"):
        out[c] = _NAN
    out["n_days"] = pd.array([pd.NA] * len(out), dtype="Int64")
    for i, rec in out.iterrows():
        if rec["kind"] not in ("test", "rules", "baseline", "validation") or rec["trial_id"] not in daily:
            continue
        ref = _reference_row(out, reference, rec["period"])
        if ref is None or ref["trial_id"] not in daily:
            continue
        d = paired_daily_difference(daily[rec["trial_id"]], daily[ref["trial_id"]])
        out.loc[i, [col, f"{col}_ci_low", f"{col}_ci_high"]] = [d["mean"], d["ci_low"], d["ci_high"]]
        out.loc[i, "n_days"] = d["n_days"]
    return out


def period_statistics(
    values: pd.DataFrame,
    *,
    reference: pd.Series | None,
    best: pd.Series | None,
    daily: Sequence[Mapping[str, float]],
    reference_daily: Mapping[str, float] | None,
    comfort: ComfortBounds,
) -> dict[str, Any]:
    """Statistics of one row on one period from its per-seed ``values`` (one row per seed, KPI columns).

    Keys: ``n`` (seeds with results), for ``energy``, ``zat``, ``tdis`` (:data:`STAT_KPIS`)
    the :func:`vavlab.protocol.stats.seed_statistics` as ``<kpi>_<stat>``;
    ``ventilation_deficit_share_median``; the humidity medians ``<kpi>_median`` of
    :data:`vavlab.kpi.metrics.HUMIDITY_KPIS` (NaN when no seed has them); ``n_meet_comfort`` (seeds within the bounds);
    ``n_beat_g36`` (seeds with less energy than the reference *and* within the bounds) and
    ``share_beat_g36``; ``gap_captured`` (of the median energy, reference → best);
    ``daily_diff_mean_kWh`` with ``daily_diff_ci_low``/``_high`` and ``n_days`` (paired over
    days, the seeds' mean per day).
    """
    out: dict[str, Any] = {"n": len(values)}
    for short, kpi in STAT_KPIS.items():
        for stat, v in seed_statistics(values[kpi].to_numpy(dtype=float)).items():
            if stat != "n":
                out[f"{short}_{stat}"] = v
    vent = values["ventilation_deficit_share"].to_numpy(dtype=float)
    out["ventilation_deficit_share_median"] = float(np.nanmedian(vent)) if np.isfinite(vent).any() else _NAN
    for kpi in HUMIDITY_KPIS:
        vals = values[kpi].to_numpy(dtype=float) if kpi in values else np.array([], dtype=float)
        out[f"{kpi}_median"] = float(np.nanmedian(vals)) if np.isfinite(vals).any() else _NAN
    meets = [comfort.met(z, t) for z, t in zip(values["zat_violation_degC"], values["tdis_Kh_per_zone"])]
    out["n_meet_comfort"] = int(sum(meets))
    ref_e = float(reference["energy_total_kWh"]) if reference is not None else _NAN
    if np.isfinite(ref_e):
        beat = [m and e < ref_e for m, e in zip(meets, values["energy_total_kWh"])]
        out["n_beat_g36"] = int(sum(beat))
        out["share_beat_g36"] = float(np.mean(beat)) if len(beat) else _NAN
    else:
        out["n_beat_g36"], out["share_beat_g36"] = pd.NA, _NAN
    best_e = float(best["energy_total_kWh"]) if best is not None else _NAN
    out["gap_captured"] = gap_captured(ref_e, out["energy_median"], best_e)
    if daily and reference_daily is not None:
        d = paired_daily_difference(list(daily), reference_daily)
        out.update(daily_diff_mean_kWh=d["mean"], daily_diff_ci_low=d["ci_low"], daily_diff_ci_high=d["ci_high"])
        out["n_days"] = d["n_days"]
    else:
        out.update(daily_diff_mean_kWh=_NAN, daily_diff_ci_low=_NAN, daily_diff_ci_high=_NAN, n_days=0)
    return out


def summary_table(
    table: pd.DataFrame,
    daily: Mapping[str, Mapping[str, float]],
    *,
    presets: Sequence[str],
    baselines: Sequence[str],
    periods: Sequence[str],
    comfort: ComfortBounds,
    reference: str = "g36",
    best: str = "search",
    sources: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """summary.parquet: one row per (row, period); learned rows first (``presets``, in their
    order), then the baselines. A learned row's results on a test period are its ``test`` trials
    (a rules row's: its ``rules`` trials), on ``validation`` its selected checkpoints' validation
    trials (a rules row has none); ``n_expected`` is its training trials' count, for a rules row
    (``sources``: rules row -> its learned row) that of its learned row."""
    sources = dict(sources or {})
    rows = []
    for period in periods:
        ref = _reference_row(table, reference, period)
        ref_daily = daily.get(ref["trial_id"]) if ref is not None else None
        best_rec = _reference_row(table, best, period)
        for kind, names in (("learned", presets), ("baseline", baselines)):
            for name in names:
                if kind == "learned":
                    sel = table[(table["row"] == name) & (table["period"] == period)]
                    if period == "validation":
                        sel = sel[(sel["kind"] == "validation") & sel["selected"]]
                    else:
                        sel = sel[sel["kind"].isin(LEARNED_KINDS)]
                    trained = sources.get(name, name)  # a rules row's seeds: its learned row's trainings
                    n_seeds = int(table[(table["kind"] == "train") & (table["row"] == trained)].shape[0])
                else:
                    sel = table[(table["kind"] == "baseline") & (table["row"] == name) & (table["period"] == period)]
                    n_seeds = 1
                ok = sel[sel["status"] == "done"].sort_values("seed")
                stats = period_statistics(
                    ok,
                    reference=ref,
                    best=best_rec,
                    daily=[daily[t] for t in ok["trial_id"] if t in daily],
                    reference_daily=ref_daily,
                    comfort=comfort,
                )
                seeds = ",".join(str(int(s)) for s in ok["seed"].dropna())
                rows.append(
                    {"row": name, "kind": kind, "period": period, "n_expected": n_seeds, "seeds": seeds, **stats}
                )
    frame = pd.DataFrame(rows)
    frame["n_beat_g36"] = frame["n_beat_g36"].astype("Int64")
    return frame


def _fmt(v: Any, digits: int = 1) -> str:
    return "–" if v is None or v is pd.NA or not np.isfinite(float(v)) else f"{float(v):.{digits}f}"


def _ci(lo: Any, hi: Any, digits: int = 1) -> str:
    return "" if not np.isfinite(float(lo)) else f" [{_fmt(lo, digits)}, {_fmt(hi, digits)}]"


def _cell(rec: pd.Series) -> str:
    if rec["n"] == 0:
        return "–"
    if rec["kind"] == "baseline":
        return f"{_fmt(rec['energy_median'])} kWh; zat {_fmt(rec['zat_median'], 2)}; tdis {_fmt(rec['tdis_median'], 3)}"
    text = (
        f"median {_fmt(rec['energy_median'])}{_ci(rec['energy_median_ci_low'], rec['energy_median_ci_high'])}, "
        f"IQM {_fmt(rec['energy_iqm'])}{_ci(rec['energy_iqm_ci_low'], rec['energy_iqm_ci_high'])} kWh; "
        f"zat {_fmt(rec['zat_median'], 2)}{_ci(rec['zat_median_ci_low'], rec['zat_median_ci_high'], 2)}; "
        f"tdis {_fmt(rec['tdis_median'], 3)}{_ci(rec['tdis_median_ci_low'], rec['tdis_median_ci_high'], 3)}"
    )
    if rec["n_beat_g36"] is not pd.NA:
        text += f"; {int(rec['n_beat_g36'])}/{int(rec['n'])} beat G36"
    return text


def _humidity_cell(rec: pd.Series) -> str:
    """ "mean / max %; h h > 60 %" from the humidity medians ("–" without results or KPIs)."""
    mean, peak, above = (rec.get(f"{k}_median", _NAN) for k in HUMIDITY_KPIS)
    if rec["n"] == 0 or not np.isfinite(float(mean)):
        return "–"
    return f"{_fmt(mean)} / {_fmt(peak)} %; {_fmt(above)} h > 60 %"


def _diff_cell(rec: pd.Series) -> str:
    if not np.isfinite(float(rec["daily_diff_mean_kWh"])):
        return "–"
    text = f"{float(rec['daily_diff_mean_kWh']):+.2f}{_ci(rec['daily_diff_ci_low'], rec['daily_diff_ci_high'], 2)}"
    text += f" ({int(rec['n_days'])} d)"
    if np.isfinite(float(rec["gap_captured"])):
        text += f"; gap {100 * float(rec['gap_captured']):.0f} %"
    return text


def where(spec: RunSpec) -> str:
    """``"MM-DD..MM-DD, weather[, building]"`` of a period (the building named where it is not the
    generated small office)."""
    wx = Path(spec.weather).stem if spec.weather else "Chicago O'Hare TMY3"
    building = f", {Path(spec.building).stem}" if spec.building else ""
    return f"{spec.start}..{spec.end}, {wx}{building}"


def _preset_cells(name: str) -> Any:
    """The cell set a training preset trains over (None: its one training period)."""
    from vavlab.rl.presets import preset

    return preset(name).settings.get("cells")


def markdown(
    p: _Plan,
    table: pd.DataFrame,
    summary: pd.DataFrame,
    selection: Mapping[str, Any],
    cell_lines: Sequence[str] = (),
    rules_lines: Sequence[str] = (),
) -> str:
    """summary.md: the settings, the tables per row and period, the cells against G36
    (``cell_lines``, :func:`vavlab.protocol.cells.cell_markdown`), the rules rows against their
    model (``rules_lines``, :func:`vavlab.protocol.rules.rules_markdown`), every seed (a rules row's
    right after its learned row's), the failures."""
    periods = ["validation", *p.tests]

    counts = table["status"].value_counts()
    c = p.comfort
    every = "every checkpoint" if p.select_every == 1 else f"every {p.select_every}th checkpoint, the last always"
    if p.objective == "cost":
        cs = p.validation.cost
        price = cs.price if cs.is_scenario else Path(cs.price).name
        lowest = (
            f"the lowest cost (objective cost: cost_total, energy cost at the {price} price and a "
            f"{cs.demand_charge_usd_per_kw:g} $/kW demand charge; the learning reward's energy term too)"
        )
    else:
        lowest = "the lowest energy"
    over_cells = [r.row for r in p.learned if r.overrides.get("cells") or _preset_cells(r.preset)]
    trained = f"Trained on {where(p.train_spec)}"
    if over_cells:
        home = [r for r in p.presets if r not in over_cells]
        trained = f"Trained over the train cells of their cell set ({', '.join(over_cells)})" + (
            f", on {where(p.train_spec)} ({', '.join(home)})" if home else ""
        )
    lines = [
        "# Evaluation protocol",
        "",
        f"{trained} (presets {', '.join(p.presets)}; seeds "
        f"{', '.join(map(str, p.seeds))}; episodes: {p.episodes or 'the preset’s'}). Checkpoint selected on the "
        f"validation period {where(p.validation)}: {lowest} with ZAT violation ≤ {c.zat_max} °C·h and "
        f"tdis ≤ {c.tdis_max} K·h/zone ({every}). Tested on: "
        + "; ".join(f"{k} ({where(v)})" for k, v in p.tests.items())
        + ".",
        "",
        f"{len(table)} trials: {int(counts.get('done', 0))} done, {int(counts.get('failed', 0))} failed, "
        f"{int(counts.get('not run', 0))} not run.",
        "",
        "## Energy and comfort",
        "",
        (
            "Learned rows: over the seeds, the median and the IQM of the electric energy [kWh] with "
            f"{CONFIDENCE:.0%} percentile-bootstrap CIs in brackets ({N_RESAMPLES} resamples over the seeds; "
            f"only with ≥ {MIN_VALUES_FOR_CI} seeds), the median occupied ZAT violation [°C·h] and tdis "
            "[K·h/zone] with their CIs, and the seeds with less energy than G36 on that period within the "
            "comfort bounds. "
            "Baselines: one run. The validation column shows the selected checkpoints on the validation period."
        ),
        "",
    ]
    header = ["controller", *periods]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for (row, kind), grp in summary.groupby(["row", "kind"], sort=False):
        by_period = grp.set_index("period")
        first = by_period.iloc[0]
        n = int(first["n_expected"])
        label = f"{row} ({n} seed{'s' if n != 1 else ''})" if kind == "learned" else row
        lines.append("| " + " | ".join([label, *(_cell(by_period.loc[q]) for q in periods)]) + " |")
    lines += [
        "",
        "## Humidity",
        "",
        (
            "Occupied zone relative humidity (vavlab.kpi.metrics.humidity_kpis): mean / maximum [%] and hours "
            "above 60 % RH [h/zone]; learned rows: medians over the seeds, baselines: one run."
        ),
        "",
    ]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for (row, _kind), grp in summary.groupby(["row", "kind"], sort=False):
        by_period = grp.set_index("period")
        lines.append("| " + " | ".join([row, *(_humidity_cell(by_period.loc[q]) for q in periods)]) + " |")
    lines += [
        "",
        "## Paired daily energy difference against G36 and the G36 → search gap",
        "",
        (
            "Per day of the period, this row's daily electric energy (learned: the seeds' mean) minus G36's on "
            f"the same day [kWh/day]: the mean over the days and its {CONFIDENCE:.0%} percentile-bootstrap CI "
            f"over the days (≥ {MIN_VALUES_FOR_CI} days); negative = less than G36. gap: the share of the energy "
            "gap between G36 and the "
            "search row captured by the median (where a search row ran)."
        ),
        "",
    ]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for (row, _kind), grp in summary.groupby(["row", "kind"], sort=False):
        if row == "g36":
            continue
        by_period = grp.set_index("period")
        lines.append("| " + " | ".join([row, *(_diff_cell(by_period.loc[q]) for q in periods)]) + " |")
    if cell_lines:
        lines += ["", *cell_lines]
    if rules_lines:
        lines += ["", *rules_lines]
    lines += ["", "## Every seed", "", "Energy [kWh] / ZAT violation [°C·h] / tdis [K·h/zone] of each seed.", ""]
    seed_header = ["preset", "seed", "checkpoint", *periods]
    lines += ["| " + " | ".join(seed_header) + " |", "|" + "---|" * len(seed_header)]
    # (row, is a rules row, selection record): a learned row's seeds, then its rules row's
    entries = [(s["preset"], False, s) for s in selection.values()]
    entries += [
        (rules, True, s) for rules, row in p.rules_rows().items() for s in selection.values() if s["preset"] == row
    ]
    for row, _rules, s in sorted(entries, key=lambda e: (e[2]["preset"], e[1], e[2]["seed"])):
        ck = "–" if s.get("checkpoint") is None else f"ep {s['checkpoint']}" + ("" if s.get("feasible") else " (!)")
        cells = []
        for q in periods:
            sel = table[(table["row"] == row) & (table["seed"] == s["seed"]) & (table["period"] == q)]
            sel = sel[sel["selected"]] if q == "validation" else sel[sel["kind"].isin(LEARNED_KINDS)]
            sel = sel[sel["status"] == "done"]
            if sel.empty:
                cells.append("–")
            else:
                r = sel.iloc[0]
                cells.append(
                    f"{_fmt(r['energy_total_kWh'])} / {_fmt(r['zat_violation_degC'], 2)} / "
                    f"{_fmt(r['tdis_Kh_per_zone'], 3)}"
                )
        lines.append("| " + " | ".join([row, str(s["seed"]), ck, *cells]) + " |")
    if any(s.get("checkpoint") is not None and not s.get("feasible") for s in selection.values()):
        lines += ["", "(!): no checkpoint met the comfort bounds on validation; the least violating one was taken."]
    bad = table[table["status"] != "done"]
    if len(bad):
        lines += ["", "## Failed or not run", "", "| trial | status | error |", "|---|---|---|"]
        for rec in bad.itertuples():
            error = str(rec.error).replace("|", "\\|").replace("\n", " ")
            lines.append(f"| {rec.trial_id} | {rec.status} | {error} |")
    return "\n".join(lines) + "\n"


def write_outputs(
    out: Path,
    p: _Plan,
    trials: Sequence[ProtocolTrial],
    blocked: Sequence[tuple[ProtocolTrial, str]],
    selection: Mapping[str, Any],
    trials_dir: Path,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Write protocol.parquet, summary.parquet, the cells (cells.parquet, cells.csv, cells.png) and
    summary.md into ``out``; returns (table, summary)."""
    table, daily = trial_table(trials, blocked, selection, trials_dir)
    table = add_paired(table, daily, "g36")
    summary = summary_table(
        table,
        daily,
        presets=p.learned_rows(),
        baselines=[b.row for b in p.baselines],
        periods=["validation", *p.tests],
        comfort=p.comfort,
        sources=p.rules_rows(),
    )
    rules = rules_vs_model(
        table, sources=p.rules_rows(), periods=list(p.tests), comfort=p.comfort, objective=p.objective
    )
    rules_lines = rules_markdown(rules, comfort=p.comfort, objective=p.objective)
    write_parquet_atomic(out / layout.PROTOCOL_TABLE, table)
    write_parquet_atomic(out / layout.SUMMARY_TABLE, summary)
    md = markdown(p, table, summary, selection, write_cells(out, p, table), rules_lines)
    write_text_atomic(out / layout.SUMMARY_MD, md)
    return table, summary


def write_cells(out: Path, p: _Plan, table: pd.DataFrame) -> list[str]:
    """Write the per-cell table (cells.parquet, cells.csv) and the heat map (cells.png, when a row
    has a result on a cell) into ``out``; the lines of summary.md's per-cell section."""
    cells = list(p.tests)
    baselines = [b.row for b in p.baselines]
    frame = cell_table(table, cells=cells, presets=p.learned_rows(), baselines=baselines)
    write_parquet_atomic(out / layout.CELLS_TABLE, frame)
    write_csv_atomic(out / layout.CELLS_CSV, frame, index=False)
    per_cell = cell_statistics(frame, comfort=p.comfort)
    per_row = row_statistics(per_cell)
    matrix = heatmap_matrix(per_cell, cells=cells)
    heatmap: str | None = None
    if matrix.size and np.isfinite(matrix.to_numpy(dtype=float)).any():
        with atomic_path(out / layout.CELLS_HEATMAP) as tmp:
            plot_cell_heatmap(matrix, tmp, title="Energy change against G36 per test cell")
        heatmap = layout.CELLS_HEATMAP
    else:
        (out / layout.CELLS_HEATMAP).unlink(missing_ok=True)  # no result on any cell: no stale map
    return cell_markdown(
        per_cell,
        per_row,
        cells=cells,
        where={c: where(p.tests[c]) for c in cells},
        comfort=p.comfort,
        heatmap=heatmap,
    )
