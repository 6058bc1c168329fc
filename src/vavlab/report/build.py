"""The study report: tables, figures, rules, metadata and discussion, as Markdown and HTML.

:func:`build_report` reads a study folder laid out as :func:`vavlab.study.reproduce` writes it

- ``a2006/``, ``g36/``, ``drl/``, ``rules/``, ``refined/``: :func:`vavlab.env.run.simulate`
  outputs (``timeseries.parquet``, ``kpis.json``, ``metadata.json``; ``decisions.parquet``
  for the hybrid controllers; ``rules/`` may hold ``rule_usage_swt.png``);
- ``train/episodes.csv`` (reward terms per episode), ``extract/`` (``tree_metrics.csv``,
  ``tree_swt.png``, ``rules.md``, ``rules.json``),
- optionally ``protocol/summary.parquet`` and ``protocol/protocol.parquet`` (``vavlab protocol
  --out <study>/protocol``; or ``protocol_dir=``): the held-out evaluation over seeds,

and writes into ``out_dir``: ``report.md``, ``report.html`` (self-contained: figures as base64
PNG, tables as HTML), ``figures/fig09_….png`` … ``fig16_….png``, ``tables/table{4,5,6}.{csv,md}``,
``rules.md``. The report opens with a one-screen summary (the headline table, one row per
controller, and the "what holds" bullets of :func:`vavlab.report.discussion.discuss`). Missing
inputs (e.g. no refined rules) leave their rows or figures out and are listed under "Missing
inputs" in the report.

:func:`build_report` reads the inputs, writes the tables and figures, and hands what it
collected to :mod:`vavlab.report.sections` (the report's text, section by section), which
:mod:`vavlab.report.render` writes out as Markdown and HTML.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.errors import InputFileError
from vavlab.io.layout import CHILLER_STAGE, CHILLER_TABLE, CONTROLLER_FOLDERS, REPORT_STAGE, SEED_CONTROLLERS
from vavlab.io.results import run_metadata, write_csv_atomic, write_text_atomic
from vavlab.kpi.comfort import REFERENCE_ROW
from vavlab.kpi.cost import hourly_prices
from vavlab.kpi.metrics import energy_kwh
from vavlab.kpi.spread import MIN_SEEDS_FOR_CI, spread
from vavlab.report import figures as F
from vavlab.report.discussion import Discussion, discuss
from vavlab.report.heldout import (
    HeldOut,
    best_learned,
    cost_day_trials,
    cost_table,
    extended_best,
    heldout_table,
    learned_rows,
    load_heldout,
    offset_profile,
    offset_profile_stats,
    offset_profile_table,
    paper_vs_extended_table,
    row_label,
    seed_table,
    spread_text,
)

# the document model and its renderings live in vavlab.report.render; importable from here as before
from vavlab.report.render import Block as Block
from vavlab.report.render import demote_headings as demote_headings
from vavlab.report.render import render_html, render_markdown
from vavlab.report.render import slug as slug
from vavlab.report.render import wrap_tables as wrap_tables
from vavlab.report.sections import (
    COST_DAY_FIGURE,
    FIGURES,
    OFFSET_FIGURE,
    ReportParts,
    document,
    refined_title,
    seeds_note,
)
from vavlab.report.tables import LABELS, headline, table4, table5, table6, to_markdown
from vavlab.spec import CostSettings


@dataclass
class ControllerRun:
    """One controller's simulated results."""

    key: str
    folder: Path
    timeseries: pd.DataFrame
    kpis: dict[str, Any]
    metadata: dict[str, Any]
    decisions: pd.DataFrame | None = None


@dataclass
class ReportResult:
    """Outcome of :func:`build_report`."""

    out_dir: Path
    markdown_path: Path
    html_path: Path
    tables: dict[str, pd.DataFrame]
    figures: dict[str, Path]
    discussion: Discussion
    energy_check: dict[str, float]
    missing: list[str] = field(default_factory=list)


def load_run(folder: str | Path, key: str) -> ControllerRun:
    """Read a :func:`vavlab.env.run.simulate` output folder.

    Raises
    ------
    FileNotFoundError
        ``timeseries.parquet`` or ``kpis.json`` missing.
    """
    d = Path(folder)
    for name in ("timeseries.parquet", "kpis.json"):
        if not (d / name).is_file():
            raise InputFileError(
                f"{d / name} is missing. Fix: rerun the simulation of '{key}' (vavlab simulate or vavlab reproduce)"
            )
    ts = pd.read_parquet(d / "timeseries.parquet")
    kpis = json.loads((d / "kpis.json").read_text(encoding="utf-8"))
    meta = json.loads((d / "metadata.json").read_text(encoding="utf-8")) if (d / "metadata.json").is_file() else {}
    dec = pd.read_parquet(d / "decisions.parquet") if (d / "decisions.parquet").is_file() else None
    kpis = {k: (math.nan if v is None else v) for k, v in kpis.items() if k != "controller"}
    return ControllerRun(key, d, ts, kpis, meta, dec)


def energy_integral_kwh(ts: pd.DataFrame) -> float:
    """∫ (fan + chiller power) dt over the time series [kWh] (records: mean power × length)."""
    return energy_kwh((ts["fan_power"] + ts["chiller_power"]).to_numpy(), ts["dt_s"].to_numpy())


#: Rows a study of an earlier version has no folder for (their absence is not a missing input).
OPTIONAL = ("drl_vavlab", "rules_vavlab")

#: KPIs of the seeds table, with their column suffixes.
SEED_COLUMNS = {"energy_total_kWh": "total_kWh", "zat_violation_degC": "ZAT_violation_degC"}


def seed_kpis(seed_dirs: Mapping[int, str | Path]) -> dict[int, dict[str, dict[str, float]]]:
    """Seed -> learned controller key -> its KPIs (``kpis.json`` of each seed's result folders)."""
    out: dict[int, dict[str, dict[str, float]]] = {}
    for seed, folder in seed_dirs.items():
        out[int(seed)] = {}
        for key in SEED_CONTROLLERS:
            path = Path(folder) / CONTROLLER_FOLDERS[key] / "kpis.json"
            if path.is_file():
                data = json.loads(path.read_text(encoding="utf-8"))
                out[int(seed)][key] = {
                    k: (math.nan if v is None else float(v)) for k, v in data.items() if isinstance(v, (int, float))
                }
    return out


def representative_seed(seed_dirs: Mapping[int, str | Path]) -> int:
    """The seed whose DRL total energy is the median (for an even count the upper of the middle two).

    Its folders give the report's figures, Table 4 and rules: a typical run, not the best one.
    """
    per = seed_kpis(seed_dirs)
    ranked = sorted((k["drl"]["energy_total_kWh"], s) for s, k in per.items() if "drl" in k)
    if not ranked:
        return min(int(s) for s in seed_dirs)
    return ranked[len(ranked) // 2][1]


def median_kpis(per_seed: Mapping[int, Mapping[str, Mapping[str, float]]]) -> dict[str, dict[str, float]]:
    """Learned controller key -> the median over seeds of each of its KPIs."""
    out: dict[str, dict[str, float]] = {}
    for key in SEED_CONTROLLERS:
        runs = [k[key] for k in per_seed.values() if key in k]
        if runs:
            # numeric KPIs only (kpis.json also carries e.g. the plant-capacity block)
            names = [
                n
                for n in runs[0]
                if all(n in r and isinstance(r[n], (int, float)) and not isinstance(r[n], bool) for r in runs)
            ]
            out[key] = {n: spread(r[n] for r in runs)["median"] for n in names}
    return out


def seeds_table(per_seed: Mapping[int, Mapping[str, Mapping[str, float]]]) -> pd.DataFrame:
    """Every seed's energy and comfort of the learned controllers, then median, min, max (and the CI).

    Rows ``seed <s>``, ``median``, ``min``, ``max`` and, with at least
    :data:`~vavlab.kpi.spread.MIN_SEEDS_FOR_CI` seeds, ``CI95 low`` / ``CI95 high`` (percentile
    bootstrap of the median, :func:`vavlab.kpi.spread.median_ci`); columns
    ``<controller> total_kWh`` and ``<controller> ZAT_violation_degC``.
    """
    cols = [
        (key, kpi, f"{LABELS.get(key, key)} {suffix}")
        for key in SEED_CONTROLLERS
        if any(key in k for k in per_seed.values())
        for kpi, suffix in SEED_COLUMNS.items()
    ]
    rows: list[dict[str, Any]] = []
    for seed in sorted(per_seed):
        rows.append(
            {"row": f"seed {seed}", **{c: per_seed[seed].get(key, {}).get(kpi, math.nan) for key, kpi, c in cols}}
        )
    stats = {c: spread(per_seed[s].get(key, {}).get(kpi, math.nan) for s in per_seed) for key, kpi, c in cols}
    names = [("median", "median"), ("min", "min"), ("max", "max")]
    if len(per_seed) >= MIN_SEEDS_FOR_CI:
        names += [("CI95 low", "ci_low"), ("CI95 high", "ci_high")]
    for label, field_ in names:
        rows.append({"row": label, **{c: stats[c][field_] for _, _, c in cols}})
    return pd.DataFrame(rows)


def _seed_spreads(per_seed: Mapping[int, Mapping[str, Mapping[str, float]]]) -> dict[str, str]:
    """Learned controller key -> the spread of its total energy over the seeds (:func:`spread_text`)."""
    out = {}
    for key in SEED_CONTROLLERS:
        vals = [k[key]["energy_total_kWh"] for k in per_seed.values() if key in k]
        if len(vals) > 1:
            st = spread(vals)
            out[key] = spread_text(st["ci_low"], st["ci_high"], st["min"], st["max"], len(vals))
    return out


def _seed_context(per_seed: Mapping[int, Mapping[str, Mapping[str, float]]], rep: int) -> dict[str, Any]:
    """What the discussion says about the seeds: their list, the figures' seed, per-seed energy and comfort."""
    return {
        "seeds": sorted(per_seed),
        "n_seeds": len(per_seed),
        "representative_seed": rep,
        "seed_energy": {
            key: {s: k[key]["energy_total_kWh"] for s, k in per_seed.items() if key in k}
            for key in SEED_CONTROLLERS
            if any(key in k for k in per_seed.values())
        },
        "seed_zat": {
            key: {s: k[key]["zat_violation_degC"] for s, k in per_seed.items() if key in k}
            for key in SEED_CONTROLLERS
            if any(key in k for k in per_seed.values())
        },
    }


def _png(path: Path) -> bool:
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


def _rule_usage_figure(study: Path, re_run: ControllerRun | None, path: Path) -> Path | None:
    src = study / "rules" / "rule_usage_swt.png"
    if src.is_file():
        shutil.copyfile(src, path)
        return path
    if re_run is None or re_run.decisions is None or "swt_rule" not in re_run.decisions.columns:
        return None
    from vavlab.extract import load_rules, plot_rule_usage, rule_usage_grid

    rules_path = study / "extract" / "rules.json"
    n = (
        len(load_rules(rules_path).rulesets["swt"].rules)
        if rules_path.is_file()
        else int(re_run.decisions["swt_rule"].max())
    )
    return plot_rule_usage(rule_usage_grid(re_run.decisions, "swt"), "swt", n, path)


def _context(runs: Mapping[str, ControllerRun], study: Path, extra: Mapping[str, Any]) -> dict[str, Any]:
    ctx: dict[str, Any] = {}
    ref = runs.get("a2006") or next(iter(runs.values()), None)
    if ref is not None:
        ts = ref.timeseries
        # the run's period from its RunSpec (older folders: the loose inputs), weather as resolved
        inputs = {
            **ref.metadata.get("inputs", {}),
            **{k: v for k, v in ref.metadata.get("run_spec", {}).items() if k in ("start", "end")},
        }
        ctx.update(
            start=inputs.get("start", ts.index[0].strftime("%m-%d")),
            end=inputs.get("end", ts.index[-1].strftime("%m-%d")),
            weather=Path(str(inputs.get("weather", "unknown"))).name,
            n_days=int((ts.index - pd.Timedelta(seconds=1)).normalize().nunique()),
            outdoor_mean_C=float(np.average(ts["outdoor_drybulb"], weights=ts["dt_s"])),
            outdoor_max_C=float(ts["outdoor_drybulb"].max()),
        )
    episodes = study / "train" / "episodes.csv"
    if episodes.is_file():
        ep = pd.read_csv(episodes)
        expert, deploy = ep[ep["kind"].astype(str).str.startswith("expert")], ep[ep["kind"] == "deployment"]
        if len(expert) and len(deploy):
            ctx["reward_expert"] = float(expert["reward"].iloc[0])
            ctx["reward_deployment"] = float(deploy["reward"].iloc[-1])
    never = study / "rules" / "rules_never_fired.json"
    if never.is_file():
        ctx["never_fired"] = json.loads(never.read_text(encoding="utf-8"))
    ctx.update(extra)
    return ctx


def build_report(
    study_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    context: Mapping[str, Any] | None = None,
    stages: Mapping[str, Any] | None = None,
    controllers: Sequence[str] | None = None,
    seed_dirs: Mapping[int, str | Path] | None = None,
    protocol_dir: str | Path | None = None,
) -> ReportResult:
    """Build the report of a study folder (layout in the module docstring).

    Parameters
    ----------
    study_dir : path
        The study folder.
    out_dir : path, optional
        Where the report goes (default ``study_dir/report``).
    context : mapping, optional
        Extra facts for the discussion and metadata (``quick``, ``episodes``, ``refine``,
        ``seed``, ``refined_iteration``).
    stages : mapping, optional
        Stage name -> wall time [s] and status (``stages.json`` of the pipeline).
    controllers : sequence, optional
        Controller keys to include (default: every folder of :data:`vavlab.io.layout.CONTROLLER_FOLDERS` present).
    seed_dirs : mapping, optional
        Seed -> folder holding that seed's ``train/``, ``drl/``, ``extract/``, ``rules/`` and
        ``refined/`` (``vavlab reproduce --seeds N``). With two or more seeds the learned rows of
        Tables 5–6 and the discussion are medians over the seeds, a seeds table lists every seed
        with median, min–max (and a bootstrap CI from 5 seeds), and the figures, Table 4 and the
        rules are those of :func:`representative_seed`. Default: the learned results are in
        ``study_dir`` itself (one seed).
    protocol_dir : path, optional
        A ``vavlab protocol`` output folder (``summary.parquet``, ``protocol.parquet``): the
        section "Held-out evaluation over seeds (vavlab protocol)" and the protocol's learned
        rows in the summary. Default: ``study_dir/protocol`` when it holds a summary.parquet
        (else the section is left out).

    Raises
    ------
    InputFileError
        ``protocol_dir`` given but without a protocol summary.parquet.
    """
    inp = _collect_inputs(study_dir, out_dir, controllers, seed_dirs, protocol_dir)
    tables, profile = _tables(inp)
    _write_tables(tables, inp.out / "tables")
    figs = _figures(inp, profile)
    rules_text, refined_text = _rules_texts(inp)
    check = {k: energy_integral_kwh(ts) for k, ts in inp.series.items()}
    ctx, disc, meta = _discussion(inp, tables, context)
    doc = document(
        ReportParts(
            tables,
            figs,
            disc,
            rules_text,
            refined_text,
            meta,
            stages or {},
            inp.run_kpis,
            check,
            inp.missing,
            refined_title(ctx),
            area=floor_area_m2(inp.runs),
            seeds_note=seeds_note(ctx),
            held=inp.held,
        )
    )
    md_path = write_text_atomic(inp.out / "report.md", render_markdown(doc, prefix="figures/"))
    html_path = write_text_atomic(inp.out / "report.html", render_html(doc))
    return ReportResult(inp.out, md_path, html_path, tables, figs, disc, check, inp.missing)


@dataclass
class _Inputs:
    """What :func:`build_report` read: the folders, the controllers' runs, the held-out results, the seeds.

    ``learned``: the folder of the learned results shown (the representative seed's, or the
    study's); ``run_kpis``: each run's own KPIs; ``kpis``: the same with the learned
    controllers' replaced by the medians over the seeds; ``missing``: the inputs not found so far.
    """

    study: Path
    out: Path
    learned: Path
    held: HeldOut | None
    per_seed: dict[int, dict[str, dict[str, float]]]
    rep: int | None
    runs: dict[str, ControllerRun]
    missing: list[str]

    @property
    def run_kpis(self) -> dict[str, dict[str, Any]]:
        return {k: r.kpis for k, r in self.runs.items()}

    @property
    def kpis(self) -> dict[str, dict[str, Any]]:
        # several seeds: the learned controllers' numbers are the medians over the seeds
        medians = median_kpis(self.per_seed)
        return {k: medians.get(k, v) for k, v in self.run_kpis.items()}

    @property
    def series(self) -> dict[str, pd.DataFrame]:
        return {k: r.timeseries for k, r in self.runs.items()}

    @property
    def labels(self) -> dict[str, str]:
        return {k: LABELS.get(k, k) for k in self.runs}


def _collect_inputs(
    study_dir: str | Path,
    out_dir: str | Path | None,
    controllers: Sequence[str] | None,
    seed_dirs: Mapping[int, str | Path] | None,
    protocol_dir: str | Path | None,
) -> _Inputs:
    """Create the output folders, read the protocol results, pick the seed shown, load every run.

    Raises InputFileError when ``protocol_dir`` has no summary or no controller has results.
    """
    study = Path(study_dir)
    out = Path(out_dir) if out_dir is not None else study / REPORT_STAGE
    (out / "figures").mkdir(parents=True, exist_ok=True)
    (out / "tables").mkdir(parents=True, exist_ok=True)
    held = (
        load_heldout(protocol_dir, required=True)
        if protocol_dir is not None
        else load_heldout(study / "protocol", required=False)
    )
    per_seed = seed_kpis(seed_dirs) if seed_dirs is not None and len(seed_dirs) > 1 else {}
    rep = representative_seed(seed_dirs) if seed_dirs is not None and per_seed else None
    learned = Path(seed_dirs[rep]) if seed_dirs is not None and rep is not None else study
    missing: list[str] = []
    runs = _load_runs(study, learned, controllers, missing)
    return _Inputs(study, out, learned, held, per_seed, rep, runs, missing)


def _load_runs(
    study: Path, learned: Path, controllers: Sequence[str] | None, missing: list[str]
) -> dict[str, ControllerRun]:
    """Each controller's run (learned ones from ``learned``), the absent ones added to ``missing``."""
    runs: dict[str, ControllerRun] = {}
    for key in controllers or CONTROLLER_FOLDERS:
        folder = (learned if key in SEED_CONTROLLERS else study) / CONTROLLER_FOLDERS.get(key, key)
        if (folder / "timeseries.parquet").is_file():
            runs[key] = load_run(folder, key)
        elif key not in OPTIONAL or folder.is_dir():
            missing.append(f"{LABELS.get(key, key)} results ({folder.name}/timeseries.parquet)")
    if not runs:
        raise InputFileError(
            f"no controller results under {study} (expected e.g. a2006/timeseries.parquet). "
            "Fix: run `vavlab reproduce --out DIR` first"
        )
    return runs


#: Decimals of each table in its Markdown file.
TABLE_DIGITS = {
    "summary": 1,
    "table4": 3,
    "table5": 1,
    "table6": 2,
    "seeds": 2,
    "heldout": 1,
    "heldout_seeds": 1,
    "paper_vs_extended": 1,
    "offset_profile": 2,
    "heldout_cost": 2,
    "chillers": 1,
}


def chiller_table(study: Path) -> pd.DataFrame | None:
    """The chiller sensitivity table of ``study/chillers/sensitivity.json`` (None without one):
    kWh, change vs G36 under the same chiller [%] and the share of chiller time outside the
    curve set's data [%], per curve set and controller."""
    path = study / CHILLER_STAGE / CHILLER_TABLE
    if not path.is_file():
        return None
    rows = json.loads(path.read_text(encoding="utf-8"))["rows"]
    return pd.DataFrame(
        [
            {
                "chiller": r["chiller"],
                "controller": LABELS.get(r["controller"], r["controller"]),
                "kWh": r["energy_total_kWh"],
                "vs G36 [%]": r["vs_g36_pct"],
                "outside data [%]": 100.0
                * (r["chiller_outside_data_share"] if r["chiller_outside_data_share"] is not None else math.nan),
                "SWT outside data [%]": 100.0
                * (
                    r["chiller_chw_outside_data_share"] if r["chiller_chw_outside_data_share"] is not None else math.nan
                ),
            }
            for r in rows
        ]
    )


def _tables(inp: _Inputs) -> tuple[dict[str, pd.DataFrame], pd.DataFrame | None]:
    """The report's tables by name, and the held-out zone-offset profile (None without one)."""
    kpis = inp.kpis
    tables: dict[str, pd.DataFrame] = {
        "summary": headline(
            kpis,
            n_seeds=max(len(inp.per_seed), 1),
            extra=learned_rows(inp.held) if inp.held else (),
            spreads=_seed_spreads(inp.per_seed),
        ),
        "table5": table5(kpis),
        "table6": table6(kpis),
    }
    if inp.per_seed:
        tables["seeds"] = seeds_table(inp.per_seed)
    profile: pd.DataFrame | None = None
    if inp.held is not None:
        profile = _heldout_tables(inp.held, tables)
    chillers = chiller_table(inp.study)
    if chillers is not None:
        tables["chillers"] = chillers
    metrics_csv = inp.learned / "extract" / "tree_metrics.csv"
    if metrics_csv.is_file():
        tables["table4"] = table4(pd.read_csv(metrics_csv))
    else:
        inp.missing.append("tree metrics (extract/tree_metrics.csv)")
    return tables, profile


def _heldout_tables(held: HeldOut, tables: dict[str, pd.DataFrame]) -> pd.DataFrame | None:
    """Add the held-out tables of the protocol's results to ``tables``; return its zone-offset profile."""
    tables["heldout"] = heldout_table(held)
    per_seed_heldout = seed_table(held)
    if per_seed_heldout is not None:
        tables["heldout_seeds"] = per_seed_heldout
    pairs = paper_vs_extended_table(held)
    if pairs is not None:
        tables["paper_vs_extended"] = pairs
    profile = offset_profile(held)
    if profile is not None:
        tables["offset_profile"] = offset_profile_table(profile, periods=held.test_periods)
    costs = cost_table(held)
    if costs is not None:
        tables["heldout_cost"] = costs
    return profile


def _write_tables(tables: Mapping[str, pd.DataFrame], tab_dir: Path) -> None:
    """Each table as ``<name>.csv`` (without the ``key`` column) and ``<name>.md``."""
    for name, frame in tables.items():
        write_csv_atomic(tab_dir / f"{name}.csv", frame.drop(columns=["key"], errors="ignore"), index=False)
        write_text_atomic(tab_dir / f"{name}.md", to_markdown(frame, TABLE_DIGITS[name]))


def _figures(inp: _Inputs, profile: pd.DataFrame | None) -> dict[str, Path]:
    """Figs. 9–16 (and the held-out offset profile) into ``figures/``; the absent inputs to ``missing``."""
    fig_dir, learned, series, labels = inp.out / "figures", inp.learned, inp.series, inp.labels
    figs: dict[str, Path] = {}
    episodes_csv = learned / "train" / "episodes.csv"
    if episodes_csv.is_file():
        figs["fig09"] = F.plot_reward_components(pd.read_csv(episodes_csv), fig_dir / FIGURES["fig09"][0])
    else:
        inp.missing.append("training episodes (train/episodes.csv)")
    tree_png = learned / "extract" / "tree_swt.png"
    if tree_png.is_file():
        shutil.copyfile(tree_png, fig_dir / FIGURES["fig10"][0])
        figs["fig10"] = fig_dir / FIGURES["fig10"][0]
    else:
        inp.missing.append("SWT tree figure (extract/tree_swt.png)")
    p = _rule_usage_figure(learned, inp.runs.get("rules"), fig_dir / FIGURES["fig11"][0])
    if p is not None:
        figs["fig11"] = p
    else:
        inp.missing.append("RE rule usage (rules/decisions.parquet)")
    figs["fig12"] = F.plot_cumulative_total(series, labels, fig_dir / FIGURES["fig12"][0])
    figs["fig13"] = F.plot_hourly_heatmaps(series, labels, fig_dir / FIGURES["fig13"][0])
    figs["fig14"] = F.plot_week_all(series, labels, fig_dir / FIGURES["fig14"][0])
    figs["fig15"] = F.plot_cop_damper_boxes(series, labels, fig_dir / FIGURES["fig15"][0])
    if inp.held is not None and profile is not None:
        figs["offset_profile"] = F.plot_offset_profile(
            offset_profile_stats(profile),
            {r: row_label(r) for r in profile["row"].unique()},
            fig_dir / OFFSET_FIGURE[0],
            periods=inp.held.test_periods,
        )
    if inp.held is not None:
        figs.update(_cost_day_figures(inp.held, fig_dir))
    pair: dict[str, Any] = {k: series[k] for k in ("drl", "rules") if k in series}
    if pair:
        figs["fig16"] = F.plot_sat_flow_swt(pair, labels, fig_dir / FIGURES["fig16"][0])
    else:
        inp.missing.append("DRL/RE results for Fig. 16")
    for path in figs.values():
        if not _png(path):
            raise RuntimeError(f"figure {path} is not a PNG file")
    return figs


def _cost_day_figures(held: HeldOut, fig_dir: Path) -> dict[str, Path]:
    """Per priced test period, the day of G36's largest 15-min demand (the day that sets its demand
    charge): price, zone temperatures, offset and demand of G36, the tuned rule and each learned
    row's median-cost seed (:func:`vavlab.report.figures.plot_cost_day`); {} without cost KPIs."""
    figs: dict[str, Path] = {}
    for period in held.test_periods:
        runs = cost_day_trials(held, period)
        if row_label(REFERENCE_ROW) not in runs or len(runs) < 2:
            continue
        loaded = {label: load_run(folder, label) for label, folder in runs.items()}
        g36 = loaded[row_label(REFERENCE_ROW)]
        cost = CostSettings.from_dict(g36.metadata.get("run_spec", {}).get("cost") or {})
        day = F.peak_demand_day(g36.timeseries)
        safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", period)
        figs[f"cost_day:{period}"] = F.plot_cost_day(
            {label: run.timeseries for label, run in loaded.items()},
            hourly_prices(cost.price),
            day,
            fig_dir / COST_DAY_FIGURE[0].format(period=safe),
            demand_charge=cost.demand_charge_usd_per_kw,
            title=f"{period}, {day:%m-%d} (G36's peak-demand day): price, zone air, zone offset, 15-min demand",
        )
    return figs


def _rules_texts(inp: _Inputs) -> tuple[str, str]:
    """The extracted rules' Markdown (copied to ``rules.md``) and the refined rules' ('' when absent)."""
    rules_md = inp.learned / "extract" / "rules.md"
    rules_text = rules_md.read_text(encoding="utf-8") if rules_md.is_file() else ""
    if rules_text:
        write_text_atomic(inp.out / "rules.md", rules_text)
    else:
        inp.missing.append("extracted rules (extract/rules.md)")
    refined_md = inp.learned / "refined" / "rules.md"
    refined_text = refined_md.read_text(encoding="utf-8") if refined_md.is_file() else ""
    return rules_text, refined_text


#: Context entries the discussion reads but the run metadata leaves out.
_HIDDEN = ("never_fired", "seed_energy", "seed_zat", "n_seeds", "heldout_best", "heldout_extended")


def _discussion(
    inp: _Inputs, tables: Mapping[str, pd.DataFrame], context: Mapping[str, Any] | None
) -> tuple[dict[str, Any], Discussion, dict[str, Any]]:
    """``(context, discussion, run metadata)``: the facts of the run, seeds and protocol, and what they say."""
    extra_ctx: dict[str, Any] = {
        **(context or {}),
        **(_seed_context(inp.per_seed, inp.rep) if inp.rep is not None else {}),
    }
    if inp.held is not None:
        extra_ctx["heldout_best"] = best_learned(inp.held)
        extended = extended_best(inp.held)
        if extended:
            extra_ctx["heldout_extended"] = extended
    ctx = _context(inp.runs, inp.learned, extra_ctx)
    disc = discuss(inp.kpis, tree_table=tables.get("table4"), context=ctx)
    meta = run_metadata({k: v for k, v in ctx.items() if k not in _HIDDEN}, seed=ctx.get("seed"))
    return ctx, disc, meta


def floor_area_m2(runs: Mapping[str, ControllerRun]) -> float:
    """The run's conditioned floor area [m²]: Σ zone floor areas of its plant design
    (``metadata.json`` ``design.floor_area``), else total energy / energy intensity."""
    for run in runs.values():
        area = run.metadata.get("design", {}).get("floor_area")
        if area:
            return float(sum(area))
    for run in runs.values():
        e, i = run.kpis.get("energy_total_kWh"), run.kpis.get("energy_kWh_per_m2")
        if isinstance(e, (int, float)) and isinstance(i, (int, float)) and i > 0:
            return float(e) / float(i)
    return math.nan
