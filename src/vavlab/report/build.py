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
"""

from __future__ import annotations

import base64
import html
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
from vavlab.io.layout import CONTROLLER_FOLDERS, REPORT_STAGE, SEED_CONTROLLERS
from vavlab.io.results import run_metadata, write_csv_atomic, write_text_atomic
from vavlab.kpi.metrics import energy_kwh
from vavlab.kpi.spread import MIN_SEEDS_FOR_CI, spread
from vavlab.report import figures as F
from vavlab.report.discussion import Discussion, discuss
from vavlab.report.heldout import (
    HeldOut,
    best_learned,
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
from vavlab.report.paper import CITATION
from vavlab.report.tables import LABELS, headline, table4, table5, table6, to_html, to_markdown

#: Figure file names and captions.
FIGURES = {
    "fig09": ("fig09_reward_components.png", "Fig. 9 — reward components (Eq. 2) per training episode."),
    "fig10": (
        "fig10_swt_tree.png",
        "Fig. 10 — regression tree for the SWT setpoint (extracted from the DRL deployment).",
    ),
    "fig11": (
        "fig11_rule_usage_swt.png",
        "Fig. 11 — SWT rule fired at each 30-min step of the RE deployment (0 = no control).",
    ),
    "fig12": ("fig12_cumulative_energy.png", "Fig. 12 — cumulative electric energy per controller."),
    "fig13": ("fig13_hourly_energy.png", "Fig. 13 — hourly electric energy per controller (day × hour)."),
    "fig14": (
        "fig14_week_temperatures.png",
        "Fig. 14 — zone temperatures with the comfort band and SAT over one week, per controller.",
    ),
    "fig15": ("fig15_cop_damper.png", "Fig. 15 — chiller COP (30-min) and mean VAV damper position."),
    "fig16": ("fig16_sat_flow_swt.png", "Fig. 16 — SAT vs supply airflow coloured by the SWT setpoint, DRL vs RE."),
}


#: The held-out section's figure of the zone offset by hour.
OFFSET_FIGURE = (
    "heldout_zone_offset_by_hour.png",
    "Zone cooling-setpoint offset applied by hour of the occupied day per extended learned row and test "
    "period: mean over the seeds, band from the lowest to the highest seed; dotted: the action's bounds.",
)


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


def demote_headings(text: str, levels: int = 2) -> str:
    """Markdown with every ``#`` heading moved down ``levels`` levels (to nest a document in the report)."""
    return re.sub(r"^(#+) ", lambda m: "#" * min(len(m.group(1)) + levels, 6) + " ", text, flags=re.M)


def _refined_title(ctx: Mapping[str, Any]) -> str:
    k = ctx.get("refined_iteration")
    if k is None:
        return "Refined rules (closed-loop, DAgger)"
    note = " = the one-shot rules" if k == 0 else ""
    return f"Refined rules (closed-loop, DAgger; iteration {k}{note} kept)"


def _md_figure(name: str, caption: str, prefix: str) -> str:
    return f"![{caption}]({prefix}{name})\n\n*{caption}*\n"


def _md_to_html(text: str) -> str:
    """Markdown (generated paragraphs, bullets, rules.md) as HTML.

    Python-Markdown with its ``tables`` extension; raw HTML in the text is escaped. Nested
    documents arrive with their headings already moved down (:func:`demote_headings`).
    """
    import markdown

    md = markdown.Markdown(extensions=["tables"])
    md.preprocessors.deregister("html_block")
    md.inlinePatterns.deregister("html")
    return md.convert(text)


@dataclass(frozen=True)
class Block:
    """One block of the report document, rendered to Markdown and to HTML alike.

    ``kind``: ``"title"``, ``"heading"``, ``"text"`` (a Markdown paragraph), ``"markdown"``
    (Markdown that brings its own blank lines), ``"table"`` (``frame`` with ``digits``) or
    ``"figure"`` (``path`` with ``text`` as caption).
    """

    kind: str
    text: str = ""
    frame: pd.DataFrame | None = None
    digits: int = 2
    path: Path | None = None


def _markdown_of(block: Block, prefix: str) -> list[str]:
    if block.kind == "title":
        return [f"# {block.text}", ""]
    if block.kind == "heading":
        return [f"## {block.text}", ""]
    if block.kind == "text":
        return [block.text, ""]
    if block.kind == "markdown":
        return [block.text]
    if block.kind == "table":
        assert block.frame is not None
        return [to_markdown(block.frame, block.digits)]
    assert block.path is not None
    return [_md_figure(block.path.name, block.text, prefix)]


def slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading (lower case, punctuation dropped, spaces as hyphens)."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _html_of(block: Block) -> str:
    if block.kind == "title":
        return f"<h1>{html.escape(block.text)}</h1>"
    if block.kind == "heading":
        return f"<h2 id='{slug(block.text)}'>{html.escape(block.text)}</h2>"
    if block.kind in ("text", "markdown"):
        return _md_to_html(block.text)
    if block.kind == "table":
        assert block.frame is not None
        return to_html(block.frame, block.digits)
    assert block.path is not None
    data = base64.b64encode(block.path.read_bytes()).decode("ascii")
    caption = html.escape(block.text)
    return (
        f"<figure><img alt='{caption}' src='data:image/png;base64,{data}'><figcaption>{caption}</figcaption></figure>"
    )


def render_markdown(doc: Sequence[Block], prefix: str = "figures/") -> str:
    """The document as Markdown (figures linked under ``prefix``)."""
    return "\n".join(line for block in doc for line in _markdown_of(block, prefix))


def wrap_tables(text: str) -> str:
    """Every ``<table>`` of ``text`` inside a ``div.tablewrap`` box that scrolls horizontally (:data:`_CSS`)."""
    text = re.sub(r"<table\b", "<div class='tablewrap'><table", text)
    return text.replace("</table>", "</table></div>")


def render_html(doc: Sequence[Block]) -> str:
    """The document as one self-contained HTML page (figures embedded, tables in scroll boxes)."""
    return "\n".join(
        [
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'><title>vavlab study report</title>",
            f"<style>{_CSS}</style></head><body>",
            *(wrap_tables(_html_of(b)) for b in doc),
            "</body></html>",
        ]
    )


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
    study = Path(study_dir)
    out = Path(out_dir) if out_dir is not None else study / REPORT_STAGE
    fig_dir, tab_dir = out / "figures", out / "tables"
    fig_dir.mkdir(parents=True, exist_ok=True)
    tab_dir.mkdir(parents=True, exist_ok=True)
    missing: list[str] = []
    held = (
        load_heldout(protocol_dir, required=True)
        if protocol_dir is not None
        else load_heldout(study / "protocol", required=False)
    )
    per_seed = seed_kpis(seed_dirs) if seed_dirs is not None and len(seed_dirs) > 1 else {}
    rep = representative_seed(seed_dirs) if seed_dirs is not None and per_seed else None
    learned = Path(seed_dirs[rep]) if seed_dirs is not None and rep is not None else study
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
    labels = {k: LABELS.get(k, k) for k in runs}
    run_kpis = {k: r.kpis for k, r in runs.items()}
    # several seeds: the learned controllers' numbers are the medians over the seeds
    medians = median_kpis(per_seed)
    kpis = {k: medians.get(k, v) for k, v in run_kpis.items()}
    series = {k: r.timeseries for k, r in runs.items()}

    # -- tables -------------------------------------------------------------------------------
    tables: dict[str, pd.DataFrame] = {
        "summary": headline(
            kpis,
            n_seeds=max(len(per_seed), 1),
            extra=learned_rows(held) if held else (),
            spreads=_seed_spreads(per_seed),
        ),
        "table5": table5(kpis),
        "table6": table6(kpis),
    }
    if per_seed:
        tables["seeds"] = seeds_table(per_seed)
    profile: pd.DataFrame | None = None
    if held is not None:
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
    metrics_csv = learned / "extract" / "tree_metrics.csv"
    if metrics_csv.is_file():
        tables["table4"] = table4(pd.read_csv(metrics_csv))
    else:
        missing.append("tree metrics (extract/tree_metrics.csv)")
    digits = {
        "summary": 1,
        "table4": 3,
        "table5": 1,
        "table6": 2,
        "seeds": 2,
        "heldout": 1,
        "heldout_seeds": 1,
        "paper_vs_extended": 1,
        "offset_profile": 2,
    }
    for name, frame in tables.items():
        write_csv_atomic(tab_dir / f"{name}.csv", frame.drop(columns=["key"], errors="ignore"), index=False)
        write_text_atomic(tab_dir / f"{name}.md", to_markdown(frame, digits[name]))

    # -- figures ------------------------------------------------------------------------------
    figs: dict[str, Path] = {}
    episodes_csv = learned / "train" / "episodes.csv"
    if episodes_csv.is_file():
        figs["fig09"] = F.plot_reward_components(pd.read_csv(episodes_csv), fig_dir / FIGURES["fig09"][0])
    else:
        missing.append("training episodes (train/episodes.csv)")
    tree_png = learned / "extract" / "tree_swt.png"
    if tree_png.is_file():
        shutil.copyfile(tree_png, fig_dir / FIGURES["fig10"][0])
        figs["fig10"] = fig_dir / FIGURES["fig10"][0]
    else:
        missing.append("SWT tree figure (extract/tree_swt.png)")
    p = _rule_usage_figure(learned, runs.get("rules"), fig_dir / FIGURES["fig11"][0])
    if p is not None:
        figs["fig11"] = p
    else:
        missing.append("RE rule usage (rules/decisions.parquet)")
    figs["fig12"] = F.plot_cumulative_total(series, labels, fig_dir / FIGURES["fig12"][0])
    figs["fig13"] = F.plot_hourly_heatmaps(series, labels, fig_dir / FIGURES["fig13"][0])
    figs["fig14"] = F.plot_week_all(series, labels, fig_dir / FIGURES["fig14"][0])
    figs["fig15"] = F.plot_cop_damper_boxes(series, labels, fig_dir / FIGURES["fig15"][0])
    if held is not None and profile is not None:
        figs["offset_profile"] = F.plot_offset_profile(
            offset_profile_stats(profile),
            {r: row_label(r) for r in profile["row"].unique()},
            fig_dir / OFFSET_FIGURE[0],
            periods=held.test_periods,
        )
    pair: dict[str, Any] = {k: series[k] for k in ("drl", "rules") if k in series}
    if pair:
        figs["fig16"] = F.plot_sat_flow_swt(pair, labels, fig_dir / FIGURES["fig16"][0])
    else:
        missing.append("DRL/RE results for Fig. 16")
    for path in figs.values():
        if not _png(path):
            raise RuntimeError(f"figure {path} is not a PNG file")

    # -- rules, checks, discussion ------------------------------------------------------------
    rules_md = learned / "extract" / "rules.md"
    rules_text = rules_md.read_text(encoding="utf-8") if rules_md.is_file() else ""
    if rules_text:
        write_text_atomic(out / "rules.md", rules_text)
    else:
        missing.append("extracted rules (extract/rules.md)")
    refined_md = learned / "refined" / "rules.md"
    refined_text = refined_md.read_text(encoding="utf-8") if refined_md.is_file() else ""
    check = {k: energy_integral_kwh(ts) for k, ts in series.items()}
    extra_ctx: dict[str, Any] = {**(context or {}), **(_seed_context(per_seed, rep) if rep is not None else {})}
    if held is not None:
        extra_ctx["heldout_best"] = best_learned(held)
        extended = extended_best(held)
        if extended:
            extra_ctx["heldout_extended"] = extended
    ctx = _context(runs, learned, extra_ctx)
    disc = discuss(kpis, tree_table=tables.get("table4"), context=ctx)
    hidden = ("never_fired", "seed_energy", "seed_zat", "n_seeds", "heldout_best", "heldout_extended")
    meta = run_metadata({k: v for k, v in ctx.items() if k not in hidden}, seed=ctx.get("seed"))

    doc = _document(
        tables,
        figs,
        disc,
        rules_text,
        refined_text,
        meta,
        stages or {},
        run_kpis,
        check,
        missing,
        _refined_title(ctx),
        area=floor_area_m2(runs),
        seeds_note=_seeds_note(ctx),
        held=held,
    )
    md_path = write_text_atomic(out / "report.md", render_markdown(doc, prefix="figures/"))
    html_path = write_text_atomic(out / "report.html", render_html(doc))
    return ReportResult(out, md_path, html_path, tables, figs, disc, check, missing)


def _seeds_note(ctx: Mapping[str, Any]) -> str:
    """One sentence on where the learned numbers and figures come from ('' for one seed)."""
    if not ctx.get("n_seeds"):
        return ""
    seeds = ", ".join(map(str, ctx["seeds"]))
    return (
        f"{ctx['n_seeds']} training seeds ({seeds}): the DRL and RE rows (here and in the summary) are medians "
        f"over {ctx['n_seeds']} seeds "
        f"(every seed in the seeds table); figures, Table 4 and the rules are those of seed "
        f"{ctx['representative_seed']}, the run with the median DRL energy."
    )


def _meta_lines(meta: Mapping[str, Any], stages: Mapping[str, Any]) -> list[str]:
    inp = meta.get("inputs", {})
    lines = [
        f"- created (UTC): {meta['created_utc']}; Python {meta['python']}; {meta['platform']}",
        "- versions: " + ", ".join(f"{k} {v}" for k, v in meta["versions"].items() if v),
        f"- weather: {inp.get('weather', '?')}; period {inp.get('start', '?')}–{inp.get('end', '?')} "
        f"({inp.get('n_days', '?')} days); "
        + (
            f"seeds {', '.join(map(str, inp['seeds']))} (figures: seed {inp.get('representative_seed')}); "
            if inp.get("seeds")
            else f"seed {meta.get('seed')}; "
        )
        + f"quick mode: {bool(inp.get('quick', False))}",
        f"- SAC episodes: {inp.get('episodes', '?')} (last = deployment); refinement iterations: "
        f"{inp.get('refine', '?')}",
    ]
    if stages:
        lines.append(
            "- wall time per stage [s]: "
            + ", ".join(
                f"{name} {float(s.get('wall_time_s', math.nan)):.1f}{' (resumed: skipped)' if s.get('skipped') else ''}"
                for name, s in stages.items()
            )
        )
    return lines


def _check_lines(kpis: Mapping[str, Mapping[str, float]], check: Mapping[str, float]) -> list[str]:
    out = []
    for k, e in check.items():
        kp = float(kpis[k]["energy_total_kWh"])
        rel = abs(kp - e) / max(abs(e), 1e-12)
        out.append(
            f"- {LABELS.get(k, k)}: kpis.json {kp:.4f} kWh, ∫(fan + chiller) dt of timeseries.parquet "
            f"{e:.4f} kWh (relative difference {rel:.1e})"
        )
    return out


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


def _capacity_lines(kpis: Mapping[str, Mapping[str, Any]]) -> list[str]:
    from vavlab.kpi.capacity import overcooled_message, undersized_message

    out = []
    for k, kp in kpis.items():
        cap = kp.get("capacity")
        if not isinstance(cap, Mapping):
            out.append(f"- {LABELS.get(k, k)}: not recorded (run of an older vavlab)")
            continue
        worst = cap.get("worst_zone")
        box = cap.get("box_starved_share", {}).get(worst, 0.0) if worst else 0.0
        line = (
            f"- {LABELS.get(k, k)}: fan at full speed {cap['fan_at_max_share']:.1%} of occupied time; "
            f"most starved box {worst} {box:.1%}; zone-hours outside the plant's −30..70 °C range "
            f"{cap.get('zone_hours_out_of_plant_range', 0.0):.1f} h; undersized: "
            f"{'**yes**' if cap.get('undersized') else 'no'} (threshold {cap['undersized_share']:.0%})"
        )
        cold = cap.get("overcooled_zone")
        if cold:
            line += (
                f"; overcooled at box minimum: {'**yes**' if cap.get('overcooled') else 'no'} "
                f"({cold} {cap['overcooled_share'][cold]:.1%})"
            )
        messages = [m for m in (undersized_message(dict(cap)), overcooled_message(dict(cap))) if m]
        out.append(line + "".join(f". {m}" for m in messages))
    return out


def _document(
    tables,
    figs,
    disc,
    rules_text,
    refined_text,
    meta,
    stages,
    kpis,
    check,
    missing,
    refined_title,
    seeds_note="",
    area=math.nan,
    held: HeldOut | None = None,
) -> list[Block]:
    """The report, once, as a list of blocks (rendered by :func:`render_markdown` and :func:`render_html`)."""
    basis = "Study rows: this run (*Run metadata*), change vs this run's G36"
    if held is not None and any(k.startswith("protocol:") for k in tables["summary"]["key"]):
        basis += "; protocol rows: the protocol's first test period, change vs the protocol's G36 on it"
    doc = [
        Block("title", "vavlab study report: AHU/VAV supervisory control (A2006, G36, DRL, RE)"),
        Block("heading", "Summary"),
        Block(
            "text",
            f"{basis}. kWh: total electric energy (fan + chiller); ZAT: occupied ZAT violation from the "
            "23–25 °C band; tdis: BOPTEST discomfort; OA < V_ot: share of occupied time below the 62.1 "
            "outdoor-air flow.",
        ),
        Block("table", frame=tables["summary"], digits=1),
        Block("markdown", "".join(f"- {b}\n" for b in disc.summary) + "\n"),
        Block("text", f"Reference values: {CITATION}. vavlab values: this run (see *Run metadata*)."),
        Block("heading", "Discussion"),
        Block("markdown", disc.markdown()),
        Block("heading", "Table 4 — decision-tree accuracy"),
        Block(
            "text",
            "MAE/MSE/RMSE of the rules on the DRL deployment decisions (as the paper); CV_RMSE: "
            "out-of-fold (whole days left out).",
        ),
    ]
    doc.append(
        Block("table", frame=tables["table4"], digits=3)
        if "table4" in tables
        else Block("markdown", "*not available*\n")
    )
    doc += [
        Block("heading", "Table 5 — electric energy per controller [kWh]"),
        *([Block("text", seeds_note)] if seeds_note else []),
        Block("table", frame=tables["table5"], digits=1),
        Block("heading", "Table 6 — comfort and energy intensity"),
        Block(
            "text",
            "ZAT violation [°C·h over occupied hours, summed over zones], tdis [K·h/zone] (BOPTEST), "
            f"kWh/m² ({area:.2f} m² conditioned floor area of this run); the price of a saving: fan "
            "share of HVAC electricity [%], occupied "
            "zone RH mean/max [%] and hours above 60 % RH [h/zone], share of occupied time with "
            "outdoor air below the 62.1 V_ot [%] and the deficit [m³].",
        ),
        Block("table", frame=tables["table6"], digits=2),
    ]
    if "seeds" in tables:
        doc += [
            Block("heading", "Seeds — every training seed and the spread"),
            Block(
                "text",
                "Total electric energy [kWh] and ZAT violation [°C·h] of each seed's DRL, RE and refined RE "
                "deployments; median, min and max over the seeds"
                + (
                    " and the 95 % percentile-bootstrap CI of the median (scipy.stats.bootstrap, fixed seed)."
                    if "CI95 low" in set(tables["seeds"]["row"])
                    else f" (a bootstrap CI of the median from {MIN_SEEDS_FOR_CI} seeds on)."
                ),
            ),
            Block("table", frame=tables["seeds"], digits=2),
        ]
    if held is not None:
        doc += _heldout_blocks(held, tables, figs)
    doc += [
        Block("text", "Energy check (KPI vs time series):"),
        Block("text", "\n".join(_check_lines(kpis, check))),
        Block("heading", "Plant capacity"),
        Block(
            "text",
            "Whether the plant could meet the load (vavlab.kpi.capacity): a run is flagged undersized "
            "when the fan runs at full speed, or a box is fully open below its flow setpoint, for more "
            "than the threshold share of occupied time, and overcooled when a zone sits below the band with "
            "its box at minimum flow (no reheat); comfort failures are then the plant's.",
        ),
        Block("text", "\n".join(_capacity_lines(kpis))),
        Block("heading", "Figures"),
    ]
    doc += [Block("figure", caption, path=Path(figs[key])) for key, (_file, caption) in FIGURES.items() if key in figs]
    doc += [Block("heading", "Extracted rules"), Block("text", demote_headings(rules_text) or "*not available*")]
    if refined_text:
        doc += [Block("heading", refined_title), Block("text", demote_headings(refined_text))]
    doc += [Block("heading", "Run metadata"), Block("text", "\n".join(_meta_lines(meta, stages)))]
    if missing:
        doc += [Block("heading", "Missing inputs"), Block("text", "\n".join(f"- {m}" for m in missing))]
    return doc


def _heldout_blocks(
    held: HeldOut, tables: Mapping[str, pd.DataFrame], figs: Mapping[str, Path] | None = None
) -> list[Block]:
    """The section "Held-out evaluation over seeds (vavlab protocol)" from the protocol's files."""
    out = [
        Block("heading", "Held-out evaluation over seeds (vavlab protocol)"),
        Block(
            "text",
            f"From `{held.folder.name}/summary.parquet` (`vavlab protocol`; its settings and periods in "
            f"`{held.folder.name}/summary.md`): each learned row trained per seed, its checkpoint selected on "
            "the validation period, then tested on each period below; the baselines run once per period. "
            "kWh median [95 % bootstrap CI over the seeds] and IQM; ZAT [°C·h] and tdis [K·h/zone]: medians; "
            "beat G36: seeds with less energy than G36 within the comfort bounds; gap captured: share of the "
            "G36 → search energy gap the median captures; Δ/day: paired daily energy difference against G36 "
            "[kWh/day, CI over the days] (negative = less than G36).",
        ),
        Block("table", frame=tables["heldout"], digits=1),
    ]
    if "heldout_seeds" in tables:
        out += [
            Block("text", "Every seed on each test period: energy [kWh] / ZAT violation [°C·h] / tdis [K·h/zone]."),
            Block("table", frame=tables["heldout_seeds"], digits=1),
        ]
    if "paper_vs_extended" in tables:
        out += [
            Block("heading", "Paper actions vs extended actions (zone offset)"),
            Block(
                "text",
                "Each controller with the paper's three supervisory actions beside the same controller with "
                "the zone cooling-setpoint offset: learned rows trained with `actions=extended` (the offset a "
                "fourth action) against their paper-action row, each baseline against its rows with a fixed "
                "offset (`NAME+XK`). kWh: median over the seeds [95 % bootstrap CI] (baselines: one run); "
                "vs paper actions: change of that median from the paper-action row; ZAT [°C·h] (against the "
                "fixed 23–25 °C band, not the moved setpoint), tdis [K·h/zone], occupied zone RH mean and "
                "max [%] and hours above 60 % RH [h/zone]: medians over the seeds.",
            ),
            Block("table", frame=tables["paper_vs_extended"], digits=1),
        ]
    if "offset_profile" in tables:
        out += [
            Block(
                "text",
                "Zone offset applied by the extended learned rows' selected test deployments, per occupied "
                "hour (from each deployment's `decisions.parquet`: the mean over the period's decisions in "
                "that hour, each held 30 min): the mean over the seeds [lowest–highest seed] [K]; "
                "occupied mean: over all occupied hours.",
            ),
            Block("table", frame=tables["offset_profile"], digits=2),
        ]
        if figs and "offset_profile" in figs:
            out.append(Block("figure", OFFSET_FIGURE[1], path=Path(figs["offset_profile"])))
    return out


_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45}"
    ".tablewrap{overflow-x:auto;max-width:100%;margin:1em 0}"
    "table{border-collapse:collapse;font-size:82%}"
    "table td,table th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
    "table th{white-space:normal;overflow-wrap:anywhere;vertical-align:bottom;background:#f4f4f4}"
    "table td{white-space:nowrap}table td:first-child,table th:first-child{text-align:left}"
    "table td:first-child{white-space:normal;min-width:9em}"
    "img{max-width:100%;border:1px solid #ddd}figcaption{font-style:italic;margin-bottom:1.5em}"
)
