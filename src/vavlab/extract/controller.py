"""The rule-based (RE) controller and its rule-usage analysis (paper §4.2, Fig. 11).

:func:`rules_controller` deploys a :class:`~vavlab.extract.rules.RuleBook` through the common
hybrid controller: every 30 min of operating time the Table 3 observation vector is built,
mapped to the rules' features, and the three rule sets set SWT, economizer damper and
cooling valve together. The fired rule numbers are logged with each decision (columns
``swt_rule``, ``damper_rule``, ``valve_rule`` of ``decision_table`` / ``decisions.parquet``).

A rule book of the ``"g36"`` action set (rule sets ``sat_offset``, ``chw_offset``,
``zone_offset``) deploys as the G36-based :class:`~vavlab.control.hybrid.HybridController` a
DRL model of that set deploys as: Guideline 36 runs the fan, the boxes, the economizer (with
the high limit :func:`vavlab.env.run.simulate` gives it) and the plant, and the rules' offsets
move its SAT, chilled-water and occupied zone cooling setpoints (all 0: plain G36); the fired
rules are logged as ``sat_offset_rule``, ``chw_offset_rule``, ``zone_offset_rule``.

:func:`teacher_controller` deploys a *teacher* — any ``Callable[[np.ndarray], np.ndarray]``
from the observation vector to the physical action [SWT °C, damper -, valve -] — the same way
(used for labelling and for the teacher's own deployment KPIs in :mod:`vavlab.extract.refine`).

:func:`deploy_rules` runs the RE controller of a ``rules.json`` on a period and writes its rule
usage (the study's rules stage and the protocol's rules trials).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import ControlObservation
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import (
    ACTION_SETS,
    G36Adjustment,
    HeldAction,
    HybridController,
    SupervisoryAction,
    check_actions,
)
from vavlab.env.building_record import match_building, rename_zone_feature
from vavlab.env.observation import (
    PORTABLE_NAMES,
    TIME_FEATURE_NAMES,
    VARIANTS,
    check_variant,
    decision_table,
    observation_names,
    observation_vector,
)
from vavlab.errors import InputError, ModelCompatibilityError
from vavlab.extract.export import DECIMALS
from vavlab.extract.features import display_name
from vavlab.extract.rules import ACTION_LABELS, RuleBook, action_set_of, load_rules
from vavlab.hvac.types import PlantCommands, PlantDesign
from vavlab.spec import MODEL_YEAR, RunSpec, parse_month_day

if TYPE_CHECKING:
    from vavlab.env.loop import SimulationResult

#: A teacher policy: observation vector (Table 3 order) -> [swt °C, damper -, valve -]
#: (and the zone offset [K] for ``actions="extended"``; [sat_offset, chw_offset, zone_offset] [K]
#: for ``actions="g36"``, :func:`teacher_controller`).
Teacher = Callable[[np.ndarray], np.ndarray]


class RulesController(HybridController):
    """Hybrid controller whose supervisory actions come from a rule book (see module docstring)."""

    def __init__(
        self,
        rules: RuleBook,
        base: ASHRAE2006Controller | Guideline36Controller | None = None,
        name: str = "rules",
        shadow: HybridController | None = None,
        *,
        allow_other_building: bool = False,
        source: str = "",
    ) -> None:
        actions = action_set_of(rules.rulesets)
        super().__init__(base=base, policy=_apply_rules, name=name, actions=actions)
        if shadow is not None:
            lacking = [a for a in rules.rulesets if a not in shadow.action_names]
            if lacking:
                raise ModelCompatibilityError(
                    f"the shadow (teacher) decides {list(shadow.action_names)}, the rules also {lacking}: it "
                    "could not label those. Fix: use the teacher the rules were extracted from as the shadow"
                )
        self.rules = rules
        self.allow_other_building = bool(allow_other_building)
        self.source = source
        self.shadow = shadow
        self.fired: dict[str, int] = {}
        self._names: list[str] = []
        #: Observation variant the rules read (``"vavlab"`` when they use a calendar feature).
        self.observation_variant = rules_observation_variant(rules)

    def reset(self, design: PlantDesign, dt: float) -> None:
        super().reset(design, dt)
        if self.shadow is not None:
            self.shadow.reset(design, dt)
        self._names = observation_names(design, self.observation_variant)
        zone_map = match_building(
            self.rules.metadata.get("building"),
            design,
            what=f"rule book {self.source}".rstrip(),
            allow_other_building=self.allow_other_building,
        )
        mapped = [rename_zone_feature(f, zone_map) for f in self.rules.features]
        missing = [f for f in mapped if f not in self._names]
        if missing:
            raise ModelCompatibilityError(
                f"the rules use features {missing} that this building's observation vector lacks "
                f"(zones {list(design.zones)}). Fix: extract rules from a run of the same building"
            )
        self._index = [self._names.index(f) for f in mapped]
        self.fired = {}

    def predict(self, obs: ControlObservation) -> PlantCommands:
        n = len(self.decisions)
        if self.shadow is not None:
            self.shadow.base.predict(obs)  # keeps the shadow's base signals (A2006 min-OA loop, G36 loops) current
        cmd = super().predict(obs)
        if len(self.decisions) > n:  # a decision was logged at this step: add the fired rules
            row = self.decisions[-1]
            row.update({f"{a}_rule": self.fired[a] for a in self.rules.rulesets})
            if self.shadow is not None and self.shadow.policy is not None:
                # label the visited state with the teacher's action (DAgger), same instant and inputs
                # (every action of the rule book: the zone offset too for an extended one)
                t = self.shadow.policy(self.shadow, obs)
                row.update({f"teacher_{a}": float(getattr(t, a)) for a in self.rules.rulesets})
        return cmd

    def info(self) -> dict[str, float]:
        out = super().info()
        out.update({f"{a}_rule": float(v) for a, v in self.fired.items()})
        return out


def rules_observation_variant(book: RuleBook) -> str:
    """The observation variant a rule book reads: the one recorded at extraction
    (``metadata.observation_variant``), else ``"portable"`` when a feature is one only that
    vector has, else ``"vavlab"`` when a feature is a calendar feature
    (:data:`vavlab.env.observation.TIME_FEATURE_NAMES`), else ``"paper"``."""
    recorded = book.metadata.get("observation_variant")
    if recorded in VARIANTS:
        return str(recorded)
    if any(f in PORTABLE_ONLY for f in book.features):
        return "portable"
    return "vavlab" if any(f in TIME_FEATURE_NAMES for f in book.features) else "paper"


#: Names only a ``"portable"`` vector has (its zone aggregates and flow fraction).
PORTABLE_ONLY = frozenset(PORTABLE_NAMES[1:2] + PORTABLE_NAMES[3:12])


def _apply_rules(ctrl: RulesController, obs: ControlObservation) -> HeldAction:
    vec = observation_vector(obs, ctrl.design, variant=ctrl.observation_variant, schedule=ctrl.base.schedule)
    ctrl.last_observation = vec
    feats = {f: float(vec[i]) for f, i in zip(ctrl.rules.features, ctrl._index)}
    out = ctrl.rules.decide(feats)
    ctrl.fired = {a: int(out[f"{a}_rule"]) for a in ctrl.rules.rulesets}
    if ctrl.actions_set == "g36":
        return G36Adjustment(
            sat_offset=float(out["sat_offset"]),
            chw_offset=float(out["chw_offset"]),
            zone_offset=float(out["zone_offset"]),
        )
    return SupervisoryAction(
        swt=float(out["swt"]),
        damper=float(out["damper"]),
        valve=float(out["valve"]),
        zone_offset=float(out.get("zone_offset", 0.0)),
    )


def rules_controller(
    rules: RuleBook | str | Path,
    *,
    base: ASHRAE2006Controller | Guideline36Controller | None = None,
    name: str = "rules",
    shadow: HybridController | None = None,
    allow_other_building: bool = False,
) -> RulesController:
    """The RE controller of a rule book (or of a ``rules.json`` path).

    Parameters
    ----------
    rules : RuleBook or path
        Rules; a path is read with :func:`vavlab.extract.rules.load_rules` (a folder means
        its ``rules.json``).
    base : ASHRAE2006Controller or Guideline36Controller, optional
        Low-level fan/VAV controller (default A2006 defaults; for a rule book of the ``"g36"``
        action set Guideline 36 with its defaults, and only a Guideline36Controller).
    name : str
        Controller name in result files.
    shadow : HybridController, optional
        A teacher run alongside (its commands are discarded): at every decision its policy is
        asked for its action on the same observation, logged as ``teacher_swt``,
        ``teacher_damper``, ``teacher_valve`` and, for an extended rule book,
        ``teacher_zone_offset`` (``teacher_sat_offset``, ``teacher_chw_offset``,
        ``teacher_zone_offset`` for a ``"g36"`` one; closed-loop labelling, :mod:`vavlab.extract.refine`); it must
        decide every action of the rule book (ValueError otherwise).
    allow_other_building : bool
        Deploy on a building whose zones differ from those recorded in the rules
        (``metadata.building``), mapping zone features by zone order (same count), with a
        warning; by default that is an error.
    """
    book = rules if isinstance(rules, RuleBook) else load_rules(rules)
    source = "" if isinstance(rules, RuleBook) else str(rules)
    return RulesController(
        book, base=base, name=name, shadow=shadow, allow_other_building=allow_other_building, source=source
    )


def teacher_controller(
    teacher: Teacher,
    *,
    base: ASHRAE2006Controller | Guideline36Controller | None = None,
    name: str = "teacher",
    variant: str = "paper",
    actions: str = "paper",
) -> HybridController:
    """A hybrid controller whose actions come from ``teacher(observation_vector)``, the vector of
    observation ``variant`` (``"paper"``: Table 3; ``"vavlab"``: and the calendar features).

    ``actions`` is the action set the teacher returns (:data:`vavlab.control.hybrid.ACTION_SETS`):
    ``"paper"``, 3 values [swt °C, damper -, valve -]; ``"extended"``, 4 values, the fourth the
    zone cooling-setpoint offset [K] (applied as a DRL model's, :class:`HybridController`);
    ``"g36"``, 3 values [sat_offset K, chw_offset K, zone_offset K], offsets of Guideline 36's
    set points (the base then Guideline 36)."""
    check_variant(variant)
    key = check_actions(actions)
    names = ACTION_SETS[key]

    def policy(ctrl: HybridController, obs: ControlObservation) -> HeldAction:
        vec = observation_vector(obs, ctrl.design, variant=variant, schedule=ctrl.base.schedule)
        ctrl.last_observation = vec
        a = np.asarray(teacher(vec.astype(float)), dtype=float).reshape(-1)
        if a.shape != (len(names),) or not np.all(np.isfinite(a)):
            raise InputError(
                f"teacher returned {a!r}; expected {len(names)} finite values [{', '.join(names)}]"
                f" (actions='{actions}')"
            )
        kw = {n: float(v) for n, v in zip(names, a)}
        return G36Adjustment(**kw) if key == "g36" else SupervisoryAction(**kw)

    return HybridController(base=base, policy=policy, name=name, actions=key)


# ---------------------------------------------------------------------------------------------
# Rule usage (Fig. 11)
# ---------------------------------------------------------------------------------------------


def rule_usage_grid(
    decisions: pd.DataFrame,
    action: str,
    *,
    slot_h: float = 0.5,
    first_hour: float = 6.0,
    last_hour: float = 19.0,
    start: str | None = None,
    end: str | None = None,
) -> pd.DataFrame:
    """Day × time-of-day grid of the fired rule (0 = no control / outside operating hours).

    Parameters
    ----------
    decisions : DataFrame
        Decision table of a :class:`RulesController` (month, day, hour, ``<action>_rule``).
    action : str
    slot_h : float
        Grid resolution [h] (the 30-min control step).
    first_hour, last_hour : float
        Time-of-day span [h]; widened to cover every decision.
    start, end : str, optional
        ``MM-DD`` days to include (e.g. the run period); default the first and last decision's.

    Returns
    -------
    DataFrame
        Index: every calendar day from the first to the last decision (``MM-DD``); columns:
        slot start times ``HH:MM``; values: rule numbers (int).
    """
    col = f"{action}_rule"
    if col not in decisions.columns:
        raise InputError(f"decisions lack the column '{col}'. Fix: use the decisions of a rules controller")
    if decisions.empty:
        raise InputError("no decisions to grid (the controller never acted)")
    hours = decisions["hour"].to_numpy(dtype=float)
    lo = min(first_hour, np.floor(hours.min() / slot_h) * slot_h)
    hi = max(last_hour, (np.floor(hours.max() / slot_h) + 1) * slot_h)
    n_slots = int(round((hi - lo) / slot_h))
    dates = pd.to_datetime({"year": MODEL_YEAR, "month": decisions["month"], "day": decisions["day"]})
    first, last = dates.min(), dates.max()
    if start is not None:
        first = min(first, pd.Timestamp(parse_month_day(start, "start")))
    if end is not None:
        last = max(last, pd.Timestamp(parse_month_day(end, "end")))
    days = pd.date_range(first, last, freq="D")
    grid = np.zeros((len(days), n_slots), dtype=int)
    row = ((dates - days[0]).dt.days).to_numpy()
    slot = np.floor((hours - lo) / slot_h + 1e-9).astype(int)
    grid[row, slot] = decisions[col].to_numpy(dtype=int)
    cols = [f"{int(h):02d}:{int(round((h % 1) * 60)):02d}" for h in lo + slot_h * np.arange(n_slots)]
    return pd.DataFrame(grid, index=[d.strftime("%m-%d") for d in days], columns=cols)


def plot_rule_usage(
    grid: pd.DataFrame, action: str, n_rules: int, path: str | Path, *, title: str | None = None
) -> Path:
    """Fig. 11: the rule-usage grid as a PNG (grey = rule 0, one colour per rule, colour bar)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    from vavlab.io.results import atomic_path

    # distinct colours without the greys of tab10/tab20 (grey is rule 0)
    palette = [c for i, c in enumerate(plt.get_cmap("tab20").colors) if i not in (14, 15)]  # type: ignore[attr-defined]
    palette += list(plt.get_cmap("tab20b").colors)  # type: ignore[attr-defined]
    colours = ["#b0b0b0"] + [palette[i % len(palette)] for i in range(n_rules)]
    cmap = ListedColormap(colours)
    norm = BoundaryNorm(np.arange(-0.5, n_rules + 1.5), cmap.N)
    fig, ax = plt.subplots(figsize=(max(7.0, 0.32 * grid.shape[1] + 2.5), max(4.0, 0.28 * grid.shape[0] + 1.5)))
    im = ax.imshow(grid.to_numpy(), cmap=cmap, norm=norm, aspect="auto", interpolation="nearest")
    step = max(1, grid.shape[1] // 14)
    ax.set_xticks(range(0, grid.shape[1], step), grid.columns[::step], rotation=45, ha="right")
    ax.set_yticks(range(grid.shape[0]), grid.index)
    ax.set_xlabel("time of day (start of the 30-min control step)")
    ax.set_ylabel("date (MM-DD)")
    ax.set_title(title or f"{ACTION_LABELS[action]} rules fired by the RE controller")
    cbar = fig.colorbar(im, ax=ax, ticks=range(n_rules + 1))
    cbar.set_label("rule number (0 = no control)")
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    plt.close(fig)
    return path


def rules_never_fired(book: RuleBook, decisions: pd.DataFrame) -> dict[str, list[int]]:
    """Rule numbers of each action that no logged decision fired."""
    out = {}
    for a, rs in book.rulesets.items():
        used = set(decisions[f"{a}_rule"].astype(int)) if f"{a}_rule" in decisions.columns else set()
        out[a] = [r.number for r in rs.rules if r.number not in used]
    return out


def _fmt_value(value: float, unit: str) -> str:
    """``value`` with the decimals of ``rules.md`` plus one (so a threshold and a range end differ)."""
    text = f"{value:.{DECIMALS.get(unit, 3) + 1}f}"
    return f"{text} {unit}" if unit not in ("", "-") else text


def explain_never_fired(
    book: RuleBook, decisions: pd.DataFrame, training: pd.DataFrame | None = None
) -> dict[str, dict[int, str]]:
    """Why each rule that no decision of ``decisions`` fired never fired, per action and rule number.

    The leaves of a tree partition the inputs, so a rule fires exactly when the state is in its
    region; one that never fired had its region never visited by the deployment. The text says
    which way: a condition that held in none of the decisions (with the range the deployment's
    values of that input took), or conditions that each held sometimes but never all together
    (the most that held at once); and how many training decisions (the teacher's deployment)
    were in the region (``training``, else the rule's ``n_samples``).

    Parameters
    ----------
    decisions : DataFrame
        A rules deployment's decision table (``<action>_rule`` and the feature columns).
    training : DataFrame, optional
        The decisions the rules were fitted on (feature columns).
    """
    out: dict[str, dict[int, str]] = {}
    n = len(decisions)
    for a, rs in book.rulesets.items():
        used = set(decisions[f"{a}_rule"].astype(int)) if f"{a}_rule" in decisions.columns else set()
        out[a] = {}
        for r in rs.rules:
            if r.number in used:
                continue
            n_train = r.n_samples
            if training is not None and all(c.feature in training.columns for c in r.conditions):
                hit = np.ones(len(training), dtype=bool)
                for c in r.conditions:
                    hit &= np.asarray(c.holds(training[c.feature].to_numpy(float)), dtype=bool)
                n_train = int(hit.sum())
            seen = f"{n_train} training decision(s) of the teacher were in its region"
            absent = [c.feature for c in r.conditions if c.feature not in decisions.columns]
            if absent or n == 0:
                out[a][r.number] = f"not checked: the deployment logged no values of {absent or 'any input'}; {seen}"
                continue
            holds = [np.asarray(c.holds(decisions[c.feature].to_numpy(float)), dtype=bool) for c in r.conditions]
            never = [(c, h) for c, h in zip(r.conditions, holds) if not h.any()]
            if never:
                parts = []
                for c, _ in never:
                    x = decisions[c.feature].to_numpy(float)
                    parts.append(
                        f"{display_name(c.feature)} {c.op} {_fmt_value(c.threshold, c.unit)} held in none of the "
                        f"{n} decisions (deployment range {_fmt_value(np.nanmin(x), c.unit)} to "
                        f"{_fmt_value(np.nanmax(x), c.unit)})"
                    )
                why = "; ".join(parts)
                out[a][r.number] = f"region never visited in closed loop: {why}; {seen}"
            else:
                count = np.sum(np.vstack(holds), axis=0)
                best = int(count.max())
                out[a][r.number] = (
                    f"region never visited in closed loop: each of its {len(r.conditions)} conditions held in some "
                    f"decisions but never all together (at most {best} at once, in {int(np.sum(count == best))} "
                    f"decisions); {seen}"
                )
    return out


def rule_usage_report(book: RuleBook, decisions: pd.DataFrame, training: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per action and rule: how many decisions fired it, their share (rule 0 included), the
    training decisions in its region and, for a rule never fired, why (:func:`explain_never_fired`)."""
    rows = []
    n = max(len(decisions), 1)
    why = explain_never_fired(book, decisions, training)
    for a, rs in book.rulesets.items():
        counts: Mapping[int, int] = decisions[f"{a}_rule"].astype(int).value_counts().to_dict()
        samples = {r.number: r.n_samples for r in rs.rules}
        for number in [0] + [r.number for r in rs.rules]:
            c = int(counts.get(number, 0))
            rows.append(
                {
                    "action": a,
                    "rule": number,
                    "decisions": c,
                    "share": c / n,
                    "never_fired": c == 0,
                    "training_decisions": samples.get(number, 0),
                    "explanation": why[a].get(number, "rule 0: fires only on a missing input" if number == 0 else ""),
                }
            )
    return pd.DataFrame(rows)


def rule_usage_markdown(book: RuleBook, decisions: pd.DataFrame, training: pd.DataFrame | None = None) -> str:
    """``rule_usage.md``: per action, each rule's fired count in the deployment and, for every
    rule that never fired, why."""
    table = rule_usage_report(book, decisions, training)
    lines = [
        "# Rule usage in the rules' closed-loop deployment",
        "",
        f"{len(decisions)} decisions. A rule fires when the state is in its region; a rule that never "
        "fired is explained below.",
        "",
    ]
    for a in book.rulesets:
        t = table[table["action"] == a]
        lines += [
            f"## {ACTION_LABELS[a]}",
            "",
            "| rule | fired | share | training decisions | why never fired |",
            "|---|---|---|---|---|",
        ]
        for _, r in t.iterrows():
            expl = r["explanation"] if r["never_fired"] and r["rule"] != 0 else ""
            lines.append(
                f"| {r['rule']} | {r['decisions']} | {100 * r['share']:.1f} % | {r['training_decisions']} | {expl} |"
            )
        lines.append("")
    return "\n".join(lines)


def write_rule_usage(
    book: RuleBook,
    decisions: pd.DataFrame,
    out_dir: str | Path,
    *,
    figures: bool = True,
    start: str | None = None,
    end: str | None = None,
    training: pd.DataFrame | None = None,
) -> dict[str, Path]:
    """Rule usage of a deployment: ``rule_usage.csv``, ``rule_usage.md`` (with why each rule that
    never fired did not), ``rules_never_fired.json`` and, with ``figures``,
    ``rule_usage_<action>.png`` (Fig. 11; days ``start``–``end`` ``MM-DD``) in ``out_dir``;
    ``training``: the decisions the rules were fitted on (training counts per rule); returns
    the paths by role."""
    from vavlab.io.results import write_csv_atomic, write_json_atomic, write_text_atomic

    out = Path(out_dir)
    paths = {
        "rule_usage": write_csv_atomic(
            out / "rule_usage.csv", rule_usage_report(book, decisions, training), index=False
        ),
        "rule_usage_md": write_text_atomic(out / "rule_usage.md", rule_usage_markdown(book, decisions, training)),
        "never_fired": write_json_atomic(out / "rules_never_fired.json", rules_never_fired(book, decisions)),
    }
    if figures:
        for a in book.rulesets:
            paths[f"rule_usage_{a}"] = plot_rule_usage(
                rule_usage_grid(decisions, a, start=start, end=end),
                a,
                len(book.rulesets[a].rules),
                out / f"rule_usage_{a}.png",
            )
    return paths


def deploy_rules(
    rules_file: str | Path,
    out_dir: str | Path,
    spec: RunSpec,
    *,
    progress: bool = False,
    plots: bool = True,
) -> tuple[SimulationResult, dict[str, list[int]]]:
    """Deploy the RE controller of ``rules_file`` (a ``rules.json``) on ``spec`` into ``out_dir``.

    :func:`vavlab.env.run.simulate` (the rules file recorded as the controller's input), then the
    rule usage of the run (:func:`write_rule_usage`: ``rule_usage.csv``, ``rule_usage.md``,
    ``rules_never_fired.json`` and, with ``plots``, the Fig. 11 PNGs). Returns the simulation
    result and the rules that never fired, by action.
    """
    from vavlab.env.run import simulate

    book = load_rules(rules_file)
    ctrl = rules_controller(book)
    res = simulate(ctrl, out_dir, spec=spec, controller_inputs={"rules": rules_file}, progress=progress, plots=plots)
    dec = decision_table(ctrl, res.design)
    never = rules_never_fired(book, dec)
    write_rule_usage(book, dec, out_dir, figures=plots)
    return res, never
