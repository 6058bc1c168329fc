"""The text of the study report, section by section, as :class:`~vavlab.report.render.Block` lists.

:func:`document` assembles the report in its order (summary, discussion, Tables 4–6, seeds,
held-out evaluation, checks, plant capacity, figures, rules, run metadata, missing inputs) from
what :func:`vavlab.report.build.build_report` collected; each section is one function here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from vavlab.kpi.spread import MIN_SEEDS_FOR_CI
from vavlab.report.discussion import Discussion
from vavlab.report.heldout import HeldOut
from vavlab.report.paper import CITATION
from vavlab.report.render import Block, demote_headings
from vavlab.report.tables import LABELS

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
#: File name pattern and caption of the one-day cost figure per priced test period.
COST_DAY_FIGURE = (
    "heldout_cost_day_{period}.png",
    "One day of the test period (G36's peak-demand day, which sets its demand charge): the hourly price, the "
    "mean zone air temperature (dotted: the 23–25 °C band), the zone offset applied and the clock-aligned "
    "15-min electric demand (dashed: each run's peak over the period) of G36, the tuned rule and each learned "
    "row's median-cost seed.",
)
OFFSET_FIGURE = (
    "heldout_zone_offset_by_hour.png",
    "Zone cooling-setpoint offset applied by hour of the occupied day per extended learned row and test "
    "period: mean over the seeds, band from the lowest to the highest seed; dotted: the action's bounds.",
)


def refined_title(ctx: Mapping[str, Any]) -> str:
    """The heading of the refined rules, with the iteration kept (``ctx["refined_iteration"]``)."""
    k = ctx.get("refined_iteration")
    if k is None:
        return "Refined rules (closed-loop, DAgger)"
    note = " = the one-shot rules" if k == 0 else ""
    return f"Refined rules (closed-loop, DAgger; iteration {k}{note} kept)"


def seeds_note(ctx: Mapping[str, Any]) -> str:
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
    """The bullets of "Run metadata": when, versions, weather and period, seeds, episodes, stage times."""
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
    """One bullet per controller: its kpis.json energy beside the integral of its time series."""
    out = []
    for k, e in check.items():
        kp = float(kpis[k]["energy_total_kWh"])
        rel = abs(kp - e) / max(abs(e), 1e-12)
        out.append(
            f"- {LABELS.get(k, k)}: kpis.json {kp:.4f} kWh, ∫(fan + chiller) dt of timeseries.parquet "
            f"{e:.4f} kWh (relative difference {rel:.1e})"
        )
    return out


def _capacity_lines(kpis: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """One bullet per controller: whether its plant met the load (:mod:`vavlab.kpi.capacity`)."""
    from vavlab.kpi.capacity import overcooled_message, underheated_message, undersized_message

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
        weak = cap.get("underheated_zone")
        if weak:
            line += (
                f"; cold with reheat at capacity: {'**yes**' if cap.get('underheated') else 'no'} "
                f"({weak} {cap['underheated_share'][weak]:.1%})"
            )
        checks = (undersized_message, overcooled_message, underheated_message)
        messages = [m for m in (check(dict(cap)) for check in checks) if m]
        out.append(line + "".join(f". {m}" for m in messages))
    return out


@dataclass
class ReportParts:
    """What the report's text is made of (collected by :func:`vavlab.report.build.build_report`).

    ``kpis``: controller key -> the KPIs of its own run (the energy check and plant capacity
    read these, not the medians over seeds); ``check``: controller key -> the integral of its
    time series [kWh]; ``area``: the conditioned floor area [m²].
    """

    tables: Mapping[str, pd.DataFrame]
    figs: Mapping[str, Path]
    disc: Discussion
    rules_text: str
    refined_text: str
    meta: Mapping[str, Any]
    stages: Mapping[str, Any]
    kpis: Mapping[str, Mapping[str, Any]]
    check: Mapping[str, float]
    missing: list[str] = field(default_factory=list)
    refined_title: str = ""
    seeds_note: str = ""
    area: float = math.nan
    held: HeldOut | None = None


def document(parts: ReportParts) -> list[Block]:
    """The report, once, as a list of blocks (rendered by :func:`~vavlab.report.render.render_markdown`
    and :func:`~vavlab.report.render.render_html`)."""
    doc = [Block("title", "vavlab study report: AHU/VAV supervisory control (A2006, G36, DRL, RE)")]
    doc += summary_blocks(parts.tables, parts.disc, parts.held)
    doc += [Block("heading", "Discussion"), Block("markdown", parts.disc.markdown())]
    doc += table_blocks(parts.tables, parts.seeds_note, parts.area)
    doc += seeds_blocks(parts.tables)
    doc += chiller_blocks(parts.tables)
    if parts.held is not None:
        doc += heldout_blocks(parts.held, parts.tables, parts.figs)
    doc += check_blocks(parts.kpis, parts.check)
    doc += figure_blocks(parts.figs)
    doc += rules_blocks(parts.rules_text, parts.refined_text, parts.refined_title)
    doc += metadata_blocks(parts.meta, parts.stages, parts.missing)
    return doc


def summary_blocks(tables: Mapping[str, pd.DataFrame], disc: Discussion, held: HeldOut | None) -> list[Block]:
    """The one-screen summary: what the rows are, the headline table, the "what holds" bullets."""
    basis = "Study rows: this run (*Run metadata*), change vs this run's G36"
    if held is not None and any(k.startswith("protocol:") for k in tables["summary"]["key"]):
        basis += "; protocol rows: the protocol's first test period, change vs the protocol's G36 on it"
    return [
        Block("heading", "Summary"),
        Block(
            "text",
            f"{basis}. kWh: total electric energy (fan + chiller); ZAT: occupied ZAT violation from the "
            "23–25 °C band; tdis: BOPTEST discomfort; OA < V_ot(t): share of occupied time with the record-mean "
            "outdoor air below 98 % of the ASHRAE 62.1 multiple-zone requirement V_ot(t) = min(V_ou/E_v, "
            "V_ot,design) of the zones' flows, the same requirement for every controller.",
        ),
        Block("table", frame=tables["summary"], digits=1),
        Block("markdown", "".join(f"- {b}\n" for b in disc.summary) + "\n"),
        Block("text", f"Reference values: {CITATION}. vavlab values: this run (see *Run metadata*)."),
    ]


def table_blocks(tables: Mapping[str, pd.DataFrame], seeds_note: str, area: float) -> list[Block]:
    """Tables 4 (tree accuracy; "not available" without tree metrics), 5 (energy) and 6 (comfort)."""
    return [
        Block("heading", "Table 4 — decision-tree accuracy"),
        Block(
            "text",
            "MAE/MSE/RMSE of the rules on the DRL deployment decisions (as the paper); CV_RMSE: "
            "out-of-fold (whole days left out).",
        ),
        Block("table", frame=tables["table4"], digits=3)
        if "table4" in tables
        else Block("markdown", "*not available*\n"),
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
            "outdoor air below the 62.1 requirement V_ot(t) [%] and the deficit [m³].",
        ),
        Block("table", frame=tables["table6"], digits=2),
    ]


def seeds_blocks(tables: Mapping[str, pd.DataFrame]) -> list[Block]:
    """The seeds table with its explanation (nothing for a one-seed study)."""
    if "seeds" not in tables:
        return []
    return [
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


def chiller_blocks(tables: Mapping[str, pd.DataFrame]) -> list[Block]:
    """The section "Chiller sensitivity" (nothing without the study's chillers stage)."""
    if "chillers" not in tables:
        return []
    return [
        Block("heading", "Chiller sensitivity — the rule rows under other chiller curve sets"),
        Block(
            "text",
            "Total electric energy [kWh] of A2006, G36 and the reference rule on the study's test period "
            "with each air-cooled Chiller:Electric:EIR curve set of the EnergyPlus DataSet "
            "AirCooledChiller.idf (rescaled to the design capacity, clamped to its data as EnergyPlus does; "
            "carrier-30rb100 is the default of every other section), the change vs G36 under the same "
            "chiller, and the share of chiller-on time outside the curve set's data (either input; SWT: "
            "the leaving water alone). A saving that holds under every set does not hang on one chiller.",
        ),
        Block("table", frame=tables["chillers"], digits=1),
    ]


def check_blocks(kpis: Mapping[str, Mapping[str, Any]], check: Mapping[str, float]) -> list[Block]:
    """The energy check (KPI vs time series) and the section "Plant capacity"."""
    return [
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
    ]


def figure_blocks(figs: Mapping[str, Path]) -> list[Block]:
    """The section "Figures": Figs. 9–16 that were made, in their order, with captions."""
    return [
        Block("heading", "Figures"),
        *(Block("figure", caption, path=Path(figs[key])) for key, (_file, caption) in FIGURES.items() if key in figs),
    ]


def rules_blocks(rules_text: str, refined_text: str, refined_heading: str) -> list[Block]:
    """The extracted rules ("not available" without them), then the refined rules when there are any."""
    doc = [Block("heading", "Extracted rules"), Block("text", demote_headings(rules_text) or "*not available*")]
    if refined_text:
        doc += [Block("heading", refined_heading), Block("text", demote_headings(refined_text))]
    return doc


def metadata_blocks(meta: Mapping[str, Any], stages: Mapping[str, Any], missing: list[str]) -> list[Block]:
    """The sections "Run metadata" and, when inputs were missing, "Missing inputs"."""
    doc = [Block("heading", "Run metadata"), Block("text", "\n".join(_meta_lines(meta, stages)))]
    if missing:
        doc += [Block("heading", "Missing inputs"), Block("text", "\n".join(f"- {m}" for m in missing))]
    return doc


def heldout_blocks(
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
    if "heldout_cost" in tables:
        out += [
            Block("heading", "Cost and peak demand"),
            Block(
                "text",
                "Under the protocol's price and demand charge: cost = energy cost + demand charge on the month's "
                "largest clock-aligned 15-min electric demand [$] (learned: median [lowest–highest seed]; "
                "baselines: one run); energy / demand: the two parts (medians); peak: the largest 15-min "
                "demand [kW]; vs G36, vs search: change of the median cost from G36's and from the tuned "
                "rule's on the same period [%]; in bounds: runs within the comfort bounds.",
            ),
            Block("table", frame=tables["heldout_cost"], digits=2),
        ]
        for key, path in (figs or {}).items():
            if key.startswith("cost_day:"):
                out.append(Block("figure", f"{key.split(':', 1)[1]}: {COST_DAY_FIGURE[1]}", path=Path(path)))
    return out
