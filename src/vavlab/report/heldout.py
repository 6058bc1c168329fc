"""The held-out evaluation (``vavlab protocol``) in the study report, read from the protocol's files.

The protocol sits above the study in the layers, so the report reads its output files, never
its code: ``summary.parquet`` (per controller row and period the statistics of
:func:`vavlab.protocol.summary.period_statistics`) and, when present, ``protocol.parquet``
(one row per trial: the per-seed values).

- :func:`load_heldout`: the two frames of a protocol folder (``None`` without a summary);
- :func:`heldout_table`: one row per controller row and test period (median [CI] energy,
  IQM, comfort, seeds beating G36 at the comfort bounds, share of the G36 → search gap
  captured, paired daily difference against G36 [CI]);
- :func:`seed_table`: every seed's energy / ZAT violation / tdis per test period;
- :func:`learned_rows`: the learned rows' medians for the report's headline table;
- :func:`action_pairs` and :func:`paper_vs_extended_table`: each paper-action row
  beside its extended-action rows (learned rows trained with ``actions=extended``, baselines
  ``X`` beside their fixed-offset rows ``X+…K``), energy, comfort and humidity per test period;
- :func:`offset_profile` and :func:`offset_profile_table`: the zone cooling-setpoint
  offset the extended learned rows applied, by hour of the occupied day, over the seeds.

Older protocol folders stay readable: a protocol.json without ``settings.learned`` names its
learned rows by their presets; humidity columns missing from protocol.parquet are read from
the trials' ``sim/kpis.json`` where those are there, else they are NaN ("–").
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.control.hybrid import ZONE_OFFSET_LIMIT
from vavlab.control.offset import parse_offset_name
from vavlab.control.schedule import StudySchedule
from vavlab.errors import ConfigError, InputFileError
from vavlab.io import layout
from vavlab.kpi.comfort import REFERENCE_ROW, ComfortBounds
from vavlab.kpi.cost import COST_KPIS
from vavlab.kpi.metrics import HUMIDITY_KPIS

#: Columns of summary.parquet the report reads (written by vavlab.protocol.summary).
SUMMARY_COLUMNS = (
    "row",
    "kind",
    "period",
    "n",
    "energy_median",
    "zat_median",
    "tdis_median",
    "gap_captured",
    "daily_diff_mean_kWh",
)

#: Display names of the protocol's rows (presets and baselines); others are shown as they are.
ROW_LABELS = {
    "paper": "DRL paper preset",
    "vavlab": "DRL vavlab preset",
    "a2006": "A2006",
    "g36": "G36",
    "reference": "Reference rule",
    "search": "Search (CMA-ES rule)",
}


@dataclass(frozen=True)
class HeldOut:
    """A protocol folder's results: ``summary`` (summary.parquet), ``trials`` (protocol.parquet or
    None), ``protocol`` (protocol.json: its ``settings`` and training/baseline ``trials``; {} if absent)."""

    folder: Path
    summary: pd.DataFrame
    trials: pd.DataFrame | None
    protocol: Mapping[str, Any] = field(default_factory=dict)

    @property
    def test_periods(self) -> list[str]:
        """The test periods in the protocol's order (``validation`` excluded)."""
        return [p for p in dict.fromkeys(self.summary["period"]) if p != "validation"]


def load_heldout(folder: str | Path, *, required: bool = False) -> HeldOut | None:
    """Read ``folder/summary.parquet`` (and ``protocol.parquet`` when there).

    Returns ``None`` when the summary is absent and ``required`` is false.

    Raises
    ------
    InputFileError
        ``required`` and no summary.parquet, or a summary without the protocol's columns.
    """
    d = Path(folder)
    path = d / layout.SUMMARY_TABLE
    if not path.is_file():
        if required:
            raise InputFileError(
                f"{path} is missing. Fix: run `vavlab protocol --out {d}` first, or pass the folder that holds "
                "the protocol's summary.parquet"
            )
        return None
    summary = pd.read_parquet(path)
    lacking = [c for c in SUMMARY_COLUMNS if c not in summary.columns]
    if lacking:
        raise InputFileError(
            f"{path} lacks the columns {lacking}: not a summary.parquet of `vavlab protocol`. "
            "Fix: rerun `vavlab protocol` with this vavlab into that folder"
        )
    table = d / layout.PROTOCOL_TABLE
    trials = pd.read_parquet(table) if table.is_file() else None
    protocol: dict[str, Any] = {}
    if (d / layout.PROTOCOL_FILE).is_file():
        try:
            protocol = json.loads((d / layout.PROTOCOL_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InputFileError(
                f"{d / 'protocol.json'} is not readable JSON ({exc}). Fix: rerun `vavlab protocol` into {d}"
            ) from None
    if trials is not None:
        trials = _with_trial_kpis(trials, layout.trials_dir(d), (*HUMIDITY_KPIS, *COST_KPIS))
        summary = _summary_humidity(summary, trials)
    return HeldOut(d, summary, trials, protocol)


def _with_trial_kpis(trials: pd.DataFrame, trials_dir: Path, keys: Sequence[str]) -> pd.DataFrame:
    """protocol.parquet with the KPIs ``keys`` (humidity, cost): as written, else (a protocol that
    does not tabulate them) from each done trial's ``sim/kpis.json`` where there, else NaN."""
    out = trials.copy()
    missing = [k for k in keys if k not in out.columns]
    for k in missing:
        out[k] = math.nan
    if not missing or "trial_id" not in out.columns:
        return out
    for i, rec in out.iterrows():
        path = trials_dir / str(rec["trial_id"]) / layout.SIM_DIR / "kpis.json"
        if rec.get("status") != "done" or not path.is_file():
            continue
        try:
            kpis = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        for k in missing:
            out.loc[i, k] = _num(kpis.get(k))
    return out


def _summary_humidity(summary: pd.DataFrame, trials: pd.DataFrame) -> pd.DataFrame:
    """summary.parquet with ``<humidity kpi>_median``: as written, else the median over the row's
    done test trials (learned) or its baseline run on each test period (an older protocol)."""
    cols = [f"{k}_median" for k in HUMIDITY_KPIS]
    if all(c in summary.columns for c in cols):
        return summary
    out = summary.copy()
    for c in cols:
        if c not in out.columns:
            out[c] = math.nan
    done = trials[trials["status"] == "done"] if "status" in trials.columns else trials
    for i, rec in out.iterrows():
        if rec["period"] == "validation":
            continue
        kind = "test" if rec["kind"] == "learned" else "baseline"
        sel = done[(done["kind"] == kind) & (done["row"] == rec["row"]) & (done["period"] == rec["period"])]
        for k, c in zip(HUMIDITY_KPIS, cols):
            vals = sel[k].to_numpy(dtype=float)
            if np.isfinite(out.loc[i, c]) or not np.isfinite(vals).any():
                continue
            out.loc[i, c] = float(np.nanmedian(vals))
    return out


def row_label(row: str) -> str:
    """Display name of a protocol row."""
    return ROW_LABELS.get(row, row)


def _num(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _f(v: Any, digits: int) -> str:
    x = _num(v)
    return "–" if not math.isfinite(x) else f"{x:.{digits}f}"


def _with_ci(rec: pd.Series, key: str, digits: int, low: str | None = None, high: str | None = None) -> str:
    text = _f(rec.get(key), digits)
    lo, hi = _num(rec.get(low or f"{key}_ci_low")), _num(rec.get(high or f"{key}_ci_high"))
    if math.isfinite(lo) and math.isfinite(hi):
        text += f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return text


def heldout_table(held: HeldOut) -> pd.DataFrame:
    """One row per controller row and test period (learned rows first, as the protocol writes them).

    Columns: ``period``, ``controller``, ``seeds`` (seeds with results), ``kWh median [CI]``,
    ``kWh IQM``, ``ZAT [°C·h]`` and ``tdis [K·h/zone]`` (medians, with CIs for learned rows),
    ``beat G36`` (seeds with less energy than G36 within the comfort bounds / seeds),
    ``gap captured [%]`` (of the G36 → search energy gap), ``Δ/day vs G36 [kWh] [CI]`` (paired
    daily difference); CIs are the protocol's 95 % percentile bootstrap (NaN below 5 values).
    """
    rows = []
    for period in held.test_periods:
        for _, rec in held.summary[held.summary["period"] == period].iterrows():
            learned = rec["kind"] == "learned"
            n = int(_num(rec["n"])) if math.isfinite(_num(rec["n"])) else 0
            beat = rec.get("n_beat_g36")
            beat_txt = "–" if beat is None or beat is pd.NA or not math.isfinite(_num(beat)) else f"{int(beat)}/{n}"
            gap = _num(rec.get("gap_captured"))
            rows.append(
                {
                    "period": period,
                    "controller": row_label(str(rec["row"])),
                    "seeds": n if learned else "–",
                    "kWh median [CI]": _with_ci(rec, "energy_median", 1),
                    "kWh IQM": _f(rec.get("energy_iqm"), 1) if learned else "–",
                    "ZAT [°C·h]": _with_ci(rec, "zat_median", 2),
                    "tdis [K·h/zone]": _with_ci(rec, "tdis_median", 3),
                    "beat G36": beat_txt if rec["row"] != REFERENCE_ROW else "–",
                    "gap captured [%]": f"{100 * gap:.0f}" if math.isfinite(gap) else "–",
                    "Δ/day vs G36 [kWh] [CI]": (
                        _with_ci(rec, "daily_diff_mean_kWh", 2, "daily_diff_ci_low", "daily_diff_ci_high")
                        if rec["row"] != REFERENCE_ROW
                        else "–"
                    ),
                }
            )
    return pd.DataFrame(rows)


def seed_table(held: HeldOut) -> pd.DataFrame | None:
    """Every seed of the learned rows on each test period: energy [kWh] / ZAT [°C·h] / tdis [K·h/zone].

    From protocol.parquet (``kind == "test"``, done trials); ``None`` without it.
    """
    t = held.trials
    if t is None or t.empty:
        return None
    learned = [str(r) for r in dict.fromkeys(held.summary.loc[held.summary["kind"] == "learned", "row"])]
    tests = t[(t["kind"] == "test") & (t["status"] == "done") & t["row"].isin(learned)]
    if tests.empty:
        return None
    periods = held.test_periods
    out = []
    for (row, seed), grp in tests.groupby(["row", "seed"], sort=True):
        by = grp.set_index("period")
        cells = {
            p: (
                f"{_f(by.loc[p, 'energy_total_kWh'], 1)} / {_f(by.loc[p, 'zat_violation_degC'], 2)} / "
                f"{_f(by.loc[p, 'tdis_Kh_per_zone'], 3)}"
                if p in by.index
                else "–"
            )
            for p in periods
        }
        ck = by["checkpoint"].dropna()
        out.append(
            {
                "controller": row_label(str(row)),
                "seed": int(seed),
                "checkpoint": f"ep {int(ck.iloc[0])}" if len(ck) else "–",
                **cells,
            }
        )
    return pd.DataFrame(out)


def learned_rows(held: HeldOut, period: str | None = None) -> list[dict[str, Any]]:
    """The learned rows on one test period (default: the first) for the headline table.

    Each: ``row``, ``label`` ("DRL vavlab preset (median of N seeds, protocol <period>)"),
    ``period``, ``n``, ``energy_total_kWh`` (median), ``g36_kWh`` (the protocol's G36 on that
    period), ``zat_violation_degC``, ``tdis_Kh_per_zone`` (medians) and
    ``ventilation_deficit_share`` (median; NaN when absent).
    """
    periods = held.test_periods
    if not periods:
        return []
    p = period if period in periods else periods[0]
    s = held.summary[held.summary["period"] == p]
    ref = s[s["row"] == REFERENCE_ROW]
    g36 = _num(ref["energy_median"].iloc[0]) if len(ref) else math.nan
    out = []
    for _, rec in s[s["kind"] == "learned"].iterrows():
        n = int(_num(rec["n"]))
        out.append(
            {
                "row": str(rec["row"]),
                "label": f"{row_label(str(rec['row']))} (median of {n} seed{'s' if n != 1 else ''}, protocol {p})",
                "period": p,
                "n": n,
                "energy_total_kWh": _num(rec["energy_median"]),
                "g36_kWh": g36,
                "zat_violation_degC": _num(rec["zat_median"]),
                "tdis_Kh_per_zone": _num(rec["tdis_median"]),
                "ventilation_deficit_share": _num(rec.get("ventilation_deficit_share_median")),
                "spread": spread_text(
                    rec.get("energy_median_ci_low"),
                    rec.get("energy_median_ci_high"),
                    rec.get("energy_min"),
                    rec.get("energy_max"),
                    n,
                ),
            }
        )
    return out


def spread_text(ci_low: Any, ci_high: Any, lo: Any, hi: Any, n: int, digits: int = 1) -> str:
    """ "CI a–b" (95 % CI of the median) when finite, else "range a–b" for several values, else "–"."""
    if math.isfinite(_num(ci_low)) and math.isfinite(_num(ci_high)):
        return f"CI {_num(ci_low):.{digits}f}–{_num(ci_high):.{digits}f}"
    if n > 1 and math.isfinite(_num(lo)) and math.isfinite(_num(hi)):
        return f"range {_num(lo):.{digits}f}–{_num(hi):.{digits}f}"
    return "–"


def best_learned(held: HeldOut) -> list[dict[str, Any]]:
    """Per test period the best learned row, against G36 on that period: comfort first, the row
    with the most seeds beating G36 within the comfort bounds, then the lowest median energy (a
    row that saves more only because some seeds overheat is not called the best).

    Each: ``period``, ``row``, ``label``, ``energy_kWh``, ``g36_kWh``, ``vs_g36_pct`` (+ = more energy),
    ``n_beat`` / ``n`` (seeds beating G36 within the comfort bounds), ``diff_ci`` (the paired
    daily difference's CI, NaNs below 5 days).
    """
    out = []
    for p in held.test_periods:
        s = held.summary[held.summary["period"] == p]
        learned = s[(s["kind"] == "learned") & s["energy_median"].notna()]
        ref = s[s["row"] == REFERENCE_ROW]
        if learned.empty or ref.empty:
            continue
        n_beat = pd.to_numeric(learned["n_beat_g36"], errors="coerce") if "n_beat_g36" in learned else None
        rank = learned.assign(
            _beat=-1.0 if n_beat is None else n_beat.fillna(-1.0), _energy=learned["energy_median"].astype(float)
        ).sort_values(["_beat", "_energy"], ascending=[False, True], kind="stable")
        best = learned.loc[rank.index[0]]
        g36 = _num(ref["energy_median"].iloc[0])
        e = _num(best["energy_median"])
        beat = best.get("n_beat_g36")
        out.append(
            {
                "period": p,
                "row": str(best["row"]),
                "label": row_label(str(best["row"])),
                "energy_kWh": e,
                "g36_kWh": g36,
                "vs_g36_pct": 100.0 * (e - g36) / g36 if g36 else math.nan,
                "n_beat": int(beat) if beat is not None and beat is not pd.NA and math.isfinite(_num(beat)) else None,
                "n": int(_num(best["n"])),
                "diff_ci": (_num(best.get("daily_diff_ci_low")), _num(best.get("daily_diff_ci_high"))),
            }
        )
    return out


# -- paper actions vs extended actions ---------------------------------------------------------


@dataclass(frozen=True)
class ActionPair:
    """A paper-action row and the rows that add the zone offset to it.

    Attributes
    ----------
    kind : str
        ``learned`` or ``baseline``.
    paper : str
        The row with the paper's three actions (learned: trained with ``actions=paper``;
        baseline ``X`` without an offset).
    variants : tuple of (row, description)
        The extended rows: learned rows trained with ``actions=extended`` ("extended actions"),
        baselines ``X`` with a fixed offset ("fixed +0.5 K").
    """

    kind: str
    paper: str
    variants: tuple[tuple[str, str], ...]


def _learned_rows(held: HeldOut) -> list[dict[str, Any]]:
    """Per learned row: ``row``, ``preset``, ``overrides`` (without ``actions``) and ``actions``.

    From protocol.json's ``settings.learned`` (or, in an older protocol, its ``presets``, the
    overrides read from a ``preset+key=value`` label); the action set is the override, else the
    one the row's training trials recorded (``train.actions``), else ``paper``.
    """
    settings = held.protocol.get("settings", {}) if isinstance(held.protocol, Mapping) else {}
    trained: dict[str, str] = {}
    for t in held.protocol.get("trials", []) if isinstance(held.protocol, Mapping) else []:
        if isinstance(t, Mapping) and t.get("kind") == "train" and isinstance(t.get("train"), Mapping):
            trained.setdefault(str(t.get("row")), str(t["train"].get("actions") or "paper"))
    entries = settings.get("learned")
    if not isinstance(entries, list):
        names = settings.get("presets") or list(
            dict.fromkeys(held.summary.loc[held.summary["kind"] == "learned", "row"].astype(str))
        )
        entries = []
        for name in names:
            preset, *parts = str(name).split("+")
            overrides = dict(p.split("=", 1) for p in parts if "=" in p)
            entries.append({"row": str(name), "preset": preset, "overrides": overrides})
    out = []
    for e in entries:
        if not isinstance(e, Mapping) or "row" not in e:
            continue
        overrides = {str(k): v for k, v in dict(e.get("overrides") or {}).items()}
        actions = str(overrides.pop("actions", None) or trained.get(str(e["row"])) or "paper")
        out.append(
            {"row": str(e["row"]), "preset": str(e.get("preset", e["row"])), "overrides": overrides, "actions": actions}
        )
    return out


def _offset_of(name: str) -> tuple[str, float] | None:
    """(baseline, offset [K]) of a fixed-offset baseline name ``NAME+XK`` (:mod:`vavlab.control.offset`), else None."""
    try:
        return parse_offset_name(name)
    except ConfigError:  # an offset out of the band: not a baseline the protocol runs
        return None


def _baseline_rows(held: HeldOut) -> list[dict[str, Any]]:
    """Per baseline row: ``row``, ``base`` (its controller without an offset) and ``offset`` [K]
    (from a ``zone_offset`` keyword argument or a ``NAME+XK`` name; 0 without)."""
    settings = held.protocol.get("settings", {}) if isinstance(held.protocol, Mapping) else {}
    entries = settings.get("baselines")
    if not isinstance(entries, list):
        names = dict.fromkeys(held.summary.loc[held.summary["kind"] == "baseline", "row"].astype(str))
        entries = [{"row": n, "name": n, "kwargs": {}} for n in names]
    out = []
    for e in entries:
        if not isinstance(e, Mapping) or "row" not in e:
            continue
        name = str(e.get("name", e["row"]))
        kwargs = e.get("kwargs") or {}
        offset = _num(kwargs.get("zone_offset", 0.0)) if isinstance(kwargs, Mapping) else 0.0
        named = _offset_of(name)
        if named is not None:
            name, offset = named[0], offset + named[1]
        out.append({"row": str(e["row"]), "base": name, "offset": offset if math.isfinite(offset) else 0.0})
    return out


def action_pairs(held: HeldOut) -> list[ActionPair]:
    """The paper-action rows with their extended rows, derived from the protocol's files.

    Learned: an ``actions=extended`` row is paired with the paper-action row of the same preset
    and the same other overrides, else with that preset's row without overrides. Baselines: a
    row with a fixed offset (``g36+0.5K``) with the row of the same controller without one
    (``g36``). Rows without a partner in the protocol are left out; learned pairs come first.
    """
    learned = _learned_rows(held)
    groups: dict[tuple[str, str], list[tuple[str, str]]] = {}
    for e in learned:
        if e["actions"] != "extended":
            continue
        paper = [p for p in learned if p["actions"] != "extended" and p["preset"] == e["preset"]]
        same = [p for p in paper if p["overrides"] == e["overrides"]] or [p for p in paper if not p["overrides"]]
        if same:
            groups.setdefault(("learned", same[0]["row"]), []).append((e["row"], "extended actions"))
    bases = _baseline_rows(held)
    for b in bases:
        if b["offset"] == 0.0:
            continue
        plain = [p for p in bases if p["offset"] == 0.0 and p["base"] == b["base"]]
        if plain:
            groups.setdefault(("baseline", plain[0]["row"]), []).append((b["row"], f"fixed {b['offset']:+g} K"))
    return [ActionPair(kind, paper, tuple(v)) for (kind, paper), v in groups.items()]


def _has_results(summary_by_row: pd.DataFrame, row: str) -> bool:
    """The row is in the period's summary with at least one run."""
    if row not in summary_by_row.index:
        return False
    n = _num(summary_by_row.loc[row, "n"])
    return math.isfinite(n) and n > 0


def paper_vs_extended_table(held: HeldOut) -> pd.DataFrame | None:
    """Paper actions vs extended actions per test period; ``None`` without any extended row.

    Per :class:`ActionPair` with results on the period: its paper-action row, then each extended
    row (rows without results on the period are left out).
    Columns: ``period``, ``controller``, ``actions``, ``seeds``, ``kWh median [CI]`` (median over
    the seeds, 95 % bootstrap CI; baselines: one run), ``vs paper actions [%]`` (change of the
    median energy from the pair's paper-action row), ``ZAT [°C·h]``, ``tdis [K·h/zone]``,
    ``RH mean [%]``, ``RH max [%]``, ``h > 60 % RH [h/zone]`` (medians over the seeds).
    """
    pairs = action_pairs(held)
    if not pairs:
        return None
    rows = []
    for period in held.test_periods:
        s = held.summary[held.summary["period"] == period].set_index("row")
        for pair in pairs:
            present = [(r, d) for r, d in pair.variants if _has_results(s, r)]
            if not present:
                continue
            ref = s.loc[pair.paper] if _has_results(s, pair.paper) else None
            ref_e = _num(ref["energy_median"]) if ref is not None else math.nan
            lines = (
                [(pair.paper, "paper (3 actions)" if pair.kind == "learned" else "no offset")]
                if ref is not None
                else []
            )
            for row, what in [*lines, *present]:
                rec = s.loc[row]
                n = int(_num(rec["n"])) if math.isfinite(_num(rec["n"])) else 0
                e = _num(rec["energy_median"])
                change = 100.0 * (e - ref_e) / ref_e if row != pair.paper and ref_e else math.nan
                rows.append(
                    {
                        "period": period,
                        "controller": row_label(row),
                        "actions": what,
                        "seeds": n if pair.kind == "learned" else "–",
                        "kWh median [CI]": _with_ci(rec, "energy_median", 1),
                        "vs paper actions [%]": f"{change:+.1f}" if math.isfinite(change) else "–",
                        "ZAT [°C·h]": _f(rec.get("zat_median"), 2),
                        "tdis [K·h/zone]": _f(rec.get("tdis_median"), 3),
                        "RH mean [%]": _f(rec.get(f"{HUMIDITY_KPIS[0]}_median"), 1),
                        "RH max [%]": _f(rec.get(f"{HUMIDITY_KPIS[1]}_median"), 1),
                        "h > 60 % RH [h/zone]": _f(rec.get(f"{HUMIDITY_KPIS[2]}_median"), 1),
                    }
                )
    return pd.DataFrame(rows) if rows else None


# -- the offset's time profile -------------------------------------------------------------------

#: Column of the zone offset action in an extended deployment's decisions.parquet [K].
OFFSET_COLUMN = "zone_offset"


def applied_offset_by_hour(decisions: pd.DataFrame, *, schedule: StudySchedule | None = None) -> pd.Series | None:
    """Mean zone cooling-setpoint offset applied per clock hour of the occupied day [K].

    Each decision (``month``, ``day``, ``hour`` [h], ``day_of_week``, ``zone_offset`` [K]) holds
    for one control step of equal length (30 min), so the mean of the decisions taken in an hour
    is the time mean of the offset applied in it; the offset is applied as the hybrid controller
    applies it (limited to ±:data:`vavlab.control.hybrid.ZONE_OFFSET_LIMIT`). Occupied: the
    study schedule's occupied hours (08–19 h on working days, ``schedule``). Index: the hour's
    start (8 … 18). ``None`` without a ``zone_offset`` column (a paper-action deployment).
    """
    if OFFSET_COLUMN not in decisions.columns or decisions.empty:
        return None
    sched = schedule or StudySchedule()
    hours = decisions["hour"].to_numpy(dtype=float)
    dow = decisions["day_of_week"].to_numpy(dtype=int)
    occ = np.array([sched.occupied(h, int(d)) for h, d in zip(hours, dow)], dtype=bool)
    if not occ.any():
        return None
    applied = np.clip(decisions[OFFSET_COLUMN].to_numpy(dtype=float), -ZONE_OFFSET_LIMIT, ZONE_OFFSET_LIMIT)
    frame = pd.DataFrame({"hour": np.floor(hours[occ] + 1e-6).astype(int), "offset": applied[occ]})
    return frame.groupby("hour")["offset"].mean()


def offset_profile(held: HeldOut, *, rows: Sequence[str] | None = None) -> pd.DataFrame | None:
    """The applied zone offset by occupied hour, per extended learned row, test period and seed.

    From the selected test deployments (protocol.parquet, ``kind == "test"``, done) and their
    ``trials/<trial_id>/sim/decisions.parquet`` (:func:`applied_offset_by_hour`). Long frame:
    ``row``, ``period``, ``seed``, ``hour`` (start of the hour), ``offset_K`` [K]; ``None``
    without any extended deployment's decisions. ``rows``: the learned rows to read (default:
    those trained with ``actions=extended``).
    """
    t = held.trials
    if t is None or t.empty:
        return None
    wanted = list(rows) if rows is not None else [e["row"] for e in _learned_rows(held) if e["actions"] == "extended"]
    tests = t[(t["kind"] == "test") & (t["status"] == "done") & t["row"].isin(wanted)]
    out = []
    for rec in tests.itertuples():
        path = layout.trial_dir(held.folder, str(rec.trial_id)) / layout.SIM_DIR / "decisions.parquet"
        if not path.is_file():
            continue
        prof = applied_offset_by_hour(pd.read_parquet(path))
        if prof is None:
            continue
        for hour, v in prof.items():
            out.append(
                {
                    "row": str(rec.row),
                    "period": str(rec.period),
                    "seed": int(rec.seed),
                    "hour": int(hour),
                    "offset_K": float(v),
                }
            )
    return pd.DataFrame(out) if out else None


def offset_profile_stats(profile: pd.DataFrame) -> pd.DataFrame:
    """Over the seeds, per row, period and hour: ``mean``, ``min``, ``max``, ``std`` (ddof 1, NaN
    for one seed) of the seeds' hourly mean offsets [K], and ``n`` (seeds)."""
    g = profile.groupby(["row", "period", "hour"], sort=False)["offset_K"]
    return g.agg(mean="mean", min="min", max="max", std="std", n="count").reset_index()


def offset_profile_table(profile: pd.DataFrame, *, periods: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per occupied hour (and one for all occupied hours), one column per extended row and
    test period: "mean [min–max]" over the seeds of the applied offset [K]."""
    stats = offset_profile_stats(profile)
    order = list(periods) if periods is not None else list(dict.fromkeys(profile["period"]))
    per_seed = profile.groupby(["row", "period", "seed"], sort=False)["offset_K"].mean().reset_index()
    hours = sorted(stats["hour"].unique())
    table: dict[str, list[str]] = {"hour": [f"{h:02d}–{h + 1:02d}" for h in hours] + ["occupied mean"]}
    for row in dict.fromkeys(profile["row"]):
        for period in [p for p in order if ((stats["row"] == row) & (stats["period"] == p)).any()]:
            s = stats[(stats["row"] == row) & (stats["period"] == period)].set_index("hour")
            cells = [
                f"{s.loc[h, 'mean']:.2f} [{s.loc[h, 'min']:.2f}–{s.loc[h, 'max']:.2f}]" if h in s.index else "–"
                for h in hours
            ]
            whole = per_seed[(per_seed["row"] == row) & (per_seed["period"] == period)]["offset_K"]
            cells.append(f"{whole.mean():.2f} [{whole.min():.2f}–{whole.max():.2f}]")
            table[f"{row_label(row)}, {period} [K]"] = cells
    return pd.DataFrame(table)


def _comfort(held: HeldOut) -> ComfortBounds:
    """The protocol's comfort bounds (``protocol.json`` settings; the defaults without)."""
    c = held.protocol.get("settings", {}).get("comfort") if held.protocol else None
    return ComfortBounds(**c) if isinstance(c, Mapping) else ComfortBounds()


def best_fixed_offset(held: HeldOut, rows: Sequence[str], period: str) -> str | None:
    """The fixed-offset baseline a learned offset is compared with on ``period``: chosen as the
    protocol chooses checkpoints, on the validation period, the lowest energy among the rows
    within the comfort bounds there; without validation results for them, the lowest energy
    within the bounds on ``period`` itself. None when no row is within the bounds (a fixed
    offset that overheats the zones is no comparison at equal comfort)."""
    bounds = _comfort(held)
    for p in ("validation", period):
        s = held.summary[held.summary["period"] == p].set_index("row")
        ok = [
            r
            for r in rows
            if _has_results(s, r) and bounds.met(_num(s.loc[r, "zat_median"]), _num(s.loc[r, "tdis_median"]))
        ]
        if ok:
            return min(ok, key=lambda r: _num(s.loc[r, "energy_median"]))
    return None


def extended_best(held: HeldOut) -> list[dict[str, Any]]:
    """Per test period the extended learned row with the lowest median energy, for the summary line.

    Each: ``period``, ``row``, ``label``, ``vs_g36_pct`` (its median energy against G36 on the
    period [%], + = more), ``vs_paper_pct`` (against its paper-action row; NaN without one),
    ``fixed_row``/``fixed_vs_g36_pct`` (the best fixed-offset baseline, :func:`best_fixed_offset`;
    None/NaN without one), ``vs_fixed_pct`` (the row against that baseline [%]). Empty without
    extended learned rows or G36.
    """
    pairs = action_pairs(held)
    learned = {r: p.paper for p in pairs if p.kind == "learned" for r, _ in p.variants}
    fixed = [r for p in pairs if p.kind == "baseline" for r, _ in p.variants]
    if not learned:
        return []
    out = []
    for period in held.test_periods:
        s = held.summary[held.summary["period"] == period].set_index("row")
        if not _has_results(s, REFERENCE_ROW):
            continue
        g36 = _num(s.loc[REFERENCE_ROW, "energy_median"])
        ext = [r for r in learned if _has_results(s, r)]
        if not ext or not g36:
            continue
        best = min(ext, key=lambda r: _num(s.loc[r, "energy_median"]))
        e = _num(s.loc[best, "energy_median"])
        paper = learned[best]
        e_paper = _num(s.loc[paper, "energy_median"]) if _has_results(s, paper) else math.nan
        fbest = best_fixed_offset(held, [r for r in fixed if _has_results(s, r)], period)
        out.append(
            {
                "period": period,
                "row": best,
                "label": row_label(best),
                "vs_g36_pct": 100.0 * (e - g36) / g36,
                "vs_paper_pct": 100.0 * (e - e_paper) / e_paper if e_paper else math.nan,
                "fixed_row": fbest,
                "fixed_vs_g36_pct": (
                    100.0 * (_num(s.loc[fbest, "energy_median"]) - g36) / g36 if fbest is not None else math.nan
                ),
                "vs_fixed_pct": (
                    100.0 * (e - _num(s.loc[fbest, "energy_median"])) / _num(s.loc[fbest, "energy_median"])
                    if fbest is not None
                    else math.nan
                ),
            }
        )
    return out


#: The protocol's row of the tuned rule (``--baseline search:params=...``), the rule row the cost
#: targets compare the learned rows with.
SEARCH_ROW = "search"


def _cost_trials(held: HeldOut) -> pd.DataFrame | None:
    """The done test and baseline trials on the test periods that have a ``cost_total`` (None: none)."""
    t = held.trials
    if t is None or "cost_total" not in t.columns:
        return None
    done = t[(t["status"] == "done") & t["kind"].isin(["test", "baseline"]) & (t["period"] != "validation")]
    done = done[np.isfinite(done["cost_total"].to_numpy(dtype=float))]
    return None if done.empty else done


def _median_cost(sel: pd.DataFrame, row: str) -> float:
    vals = sel.loc[sel["row"] == row, "cost_total"].to_numpy(dtype=float)
    return float(np.median(vals)) if vals.size else math.nan


def _pct(value: float, reference: float) -> str:
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return "–"
    return f"{100.0 * (value - reference) / reference:+.1f}"


def cost_table(held: HeldOut) -> pd.DataFrame | None:
    """One row per controller row and test period under the protocol's price (None: no trial was priced).

    Columns: ``period``, ``controller``, ``seeds`` (learned: seeds with results), ``cost median
    [min–max] [$]`` (``cost_total``: energy cost + demand charge; learned: median and range over the
    seeds), ``energy / demand [$]`` (medians of ``cost_energy`` and ``cost_demand``), ``peak [kW]``
    (median of ``peak_demand_kW``, the largest clock-aligned 15-min electric demand), ``vs G36 [%]``
    and ``vs search [%]`` (the median cost against G36's and the tuned rule's on the same period),
    ``in bounds`` (seeds, or the baseline run, within the protocol's comfort bounds). The costs are
    read from protocol.parquet, else from each trial's ``sim/kpis.json``.
    """
    done = _cost_trials(held)
    if done is None:
        return None
    bounds = _comfort(held)
    rows = []
    for period in held.test_periods:
        sel = done[done["period"] == period]
        if sel.empty:
            continue
        g36, search = _median_cost(sel, REFERENCE_ROW), _median_cost(sel, SEARCH_ROW)
        order = [r for r in held.summary.loc[held.summary["period"] == period, "row"] if (sel["row"] == r).any()]
        for row in dict.fromkeys([*order, *sel["row"]]):
            r = sel[sel["row"] == row]
            learned = bool((r["kind"] == "test").any())
            cost = r["cost_total"].to_numpy(dtype=float)
            med = float(np.median(cost))
            spread = f" [{cost.min():.2f}–{cost.max():.2f}]" if learned and cost.size > 1 else ""
            ok = sum(bounds.met(_num(z), _num(d)) for z, d in zip(r["zat_violation_degC"], r["tdis_Kh_per_zone"]))
            rows.append(
                {
                    "period": period,
                    "controller": row_label(str(row)),
                    "seeds": int(cost.size) if learned else "–",
                    "cost median [min–max] [$]": f"{med:.2f}{spread}",
                    "energy / demand [$]": (
                        f"{np.median(r['cost_energy'].to_numpy(dtype=float)):.2f} / "
                        f"{np.median(r['cost_demand'].to_numpy(dtype=float)):.2f}"
                    ),
                    "peak [kW]": _f(float(np.median(r["peak_demand_kW"].to_numpy(dtype=float))), 2),
                    "vs G36 [%]": _pct(med, g36) if row != REFERENCE_ROW else "–",
                    "vs search [%]": _pct(med, search) if row != SEARCH_ROW else "–",
                    "in bounds": f"{ok}/{int(cost.size)}",
                }
            )
    return pd.DataFrame(rows) if rows else None


def cost_day_trials(held: HeldOut, period: str) -> dict[str, Path]:
    """The runs the one-day cost figure shows on test period ``period``: label → the trial's ``sim`` folder.

    G36, the tuned rule (``search``) where the protocol ran it, and for each learned row its
    median-cost seed (of an even count, the lower of the two middle seeds), labelled with the seed.
    """
    done = _cost_trials(held)
    out: dict[str, Path] = {}
    if done is None:
        return out
    sel = done[done["period"] == period]
    folder = layout.trials_dir(held.folder)
    for row in (REFERENCE_ROW, SEARCH_ROW):
        r = sel[(sel["row"] == row) & (sel["kind"] == "baseline")]
        if not r.empty:
            out[row_label(row)] = folder / str(r.iloc[0]["trial_id"]) / layout.SIM_DIR
    for row in dict.fromkeys(sel.loc[sel["kind"] == "test", "row"]):
        r = sel[(sel["row"] == row) & (sel["kind"] == "test")].sort_values(["cost_total", "seed"], kind="stable")
        pick = r.iloc[(len(r) - 1) // 2]
        out[f"{row_label(str(row))} (seed {int(pick['seed'])}, median cost)"] = (
            folder / str(pick["trial_id"]) / layout.SIM_DIR
        )
    return out
