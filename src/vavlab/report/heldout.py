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
- :func:`learned_rows`: the learned rows' medians for the report's headline table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from vavlab.errors import InputFileError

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

#: The protocol's reference row (seeds beating it, paired differences).
REFERENCE_ROW = "g36"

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
    """A protocol folder's results: ``summary`` (summary.parquet), ``trials`` (protocol.parquet or None)."""

    folder: Path
    summary: pd.DataFrame
    trials: pd.DataFrame | None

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
    path = d / "summary.parquet"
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
    trials = pd.read_parquet(d / "protocol.parquet") if (d / "protocol.parquet").is_file() else None
    return HeldOut(d, summary, trials)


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
    """Per test period the learned row with the lowest median energy, against G36 on that period.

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
        best = learned.loc[learned["energy_median"].astype(float).idxmin()]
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
