"""The protocol's rules rows against their learned rows: what the extracted rules keep of the model.

A rules row ``<row>/rules`` (:func:`vavlab.protocol.run.rules_row`) holds, per seed and test
period, the IF-THEN rules extracted from the seed's selected checkpoint (on its validation
deployment) and deployed on the test period. :func:`rules_vs_model` compares them with the
checkpoint's own test deployment on the same period, seed by seed; :func:`rules_markdown` is
summary.md's section. The target: the rules within :data:`RULES_WITHIN_PCT` % of their model's
energy (with ``objective="cost"``: its ``cost_total``) at the same comfort bounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from vavlab.kpi.comfort import ComfortBounds
from vavlab.protocol.cells import change_pct

#: The rules of a seed are "within" its model when their objective KPI is at most this much
#: above the model's on the same period [%] and they meet the comfort bounds.
RULES_WITHIN_PCT = 2.0
#: Columns of :func:`rules_vs_model`.
RULES_COLUMNS = (
    "rules_row",
    "row",
    "period",
    "n",
    "energy_rules_median_kWh",
    "energy_model_median_kWh",
    "energy_change_pct",
    "cost_rules_median",
    "cost_model_median",
    "cost_change_pct",
    "n_rules_meet_comfort",
    "n_model_meet_comfort",
    "n_within",
)

_NAN = float("nan")


def objective_kpi(objective: str) -> str:
    """The KPI the protocol's ``objective`` minimises: ``cost_total`` or ``energy_total_kWh``."""
    return "cost_total" if objective == "cost" else "energy_total_kWh"


def _median(values: pd.Series) -> float:
    v = values.to_numpy(dtype=float)
    return float(np.nanmedian(v)) if np.isfinite(v).any() else _NAN


def rules_vs_model(
    table: pd.DataFrame,
    *,
    sources: Mapping[str, str],
    periods: Sequence[str],
    comfort: ComfortBounds | None = None,
    objective: str = "energy",
    within_pct: float = RULES_WITHIN_PCT,
) -> pd.DataFrame:
    """Per rules row (``sources``: rules row -> its learned row) and test period, from ``table``
    (``protocol.parquet``): over the seeds where both the rules trial and the learned row's test
    trial are done (``n``), the medians of the energy and of ``cost_total`` of the rules and of the
    model, and the change of the rules' median against the model's [%]; the seeds meeting the
    ``comfort`` bounds (rules, model); ``n_within``: seeds whose rules are at most ``within_pct`` %
    above their own model in the ``objective``'s KPI and meet the bounds. Columns
    :data:`RULES_COLUMNS`, rules rows and periods in the given orders."""
    bounds = comfort or ComfortBounds()
    kpi = objective_kpi(objective)
    done = table[table["status"] == "done"]
    out: list[dict[str, Any]] = []
    for rules_row, row in sources.items():
        for period in periods:
            here = done[done["period"] == period]
            mine = here[(here["kind"] == "rules") & (here["row"] == rules_row)].set_index("seed")
            model = here[(here["kind"] == "test") & (here["row"] == row)].set_index("seed")
            seeds = sorted(set(mine.index.dropna()) & set(model.index.dropna()))
            r, m = mine.loc[seeds], model.loc[seeds]
            rec: dict[str, Any] = {"rules_row": rules_row, "row": row, "period": period, "n": len(seeds)}
            for short, col, unit in (("energy", "energy_total_kWh", "_kWh"), ("cost", "cost_total", "")):
                a, b = _median(r[col]) if col in r else _NAN, _median(m[col]) if col in m else _NAN
                rec[f"{short}_rules_median{unit}"], rec[f"{short}_model_median{unit}"] = a, b
                rec[f"{short}_change_pct"] = change_pct(a, b)
            met_r = [bounds.met(z, t) for z, t in zip(r["zat_violation_degC"], r["tdis_Kh_per_zone"])]
            met_m = [bounds.met(z, t) for z, t in zip(m["zat_violation_degC"], m["tdis_Kh_per_zone"])]
            within = [
                bool(ok and np.isfinite(c) and c <= within_pct)
                for ok, c in zip(met_r, (change_pct(a, b) for a, b in zip(r[kpi], m[kpi])))
            ]
            rec.update(n_rules_meet_comfort=sum(met_r), n_model_meet_comfort=sum(met_m), n_within=sum(within))
            out.append(rec)
    frame = pd.DataFrame(out, columns=list(RULES_COLUMNS))
    for col in RULES_COLUMNS[4:10]:
        frame[col] = frame[col].astype(float)
    return frame


def _fmt(v: float, digits: int = 1) -> str:
    return "–" if not np.isfinite(v) else f"{v:.{digits}f}"


def _change(v: float) -> str:
    return "–" if not np.isfinite(v) else f"{v:+.1f} %"


def rules_markdown(
    frame: pd.DataFrame,
    *,
    comfort: ComfortBounds,
    objective: str = "energy",
    within_pct: float = RULES_WITHIN_PCT,
) -> list[str]:
    """The lines of summary.md's section on the rules rows (a :func:`rules_vs_model` frame); none
    without rules rows."""
    if frame.empty:
        return []
    what = "cost (cost_total)" if objective == "cost" else "energy"
    lines = [
        "## Rules against their model",
        "",
        (
            "Each rules row holds the IF-THEN rules extracted (`vavlab extract` defaults) from its learned row's "
            "selected checkpoint on the validation period, deployed on each test period. Per test period, over "
            "the seeds where both ran (n): the median energy [kWh] and cost of the rules and of the model, the "
            f"change of the rules against the model [%], the seeds meeting the comfort bounds (ZAT violation ≤ "
            f"{comfort.zat_max} °C·h, tdis ≤ {comfort.tdis_max} K·h/zone; rules / model), and the seeds whose "
            f"rules are within +{within_pct:g} % of their own model's {what} at the comfort bounds (the target)."
        ),
        "",
        "| rules | period | n | energy rules / model [kWh] | energy change | cost rules / model | cost change "
        f"| comfort met (rules / model) | within {within_pct:g} % of the model's {what} |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for rec in frame.itertuples():
        n = int(rec.n)
        lines.append(
            f"| {rec.rules_row} | {rec.period} | {n} | {_fmt(rec.energy_rules_median_kWh)} / "
            f"{_fmt(rec.energy_model_median_kWh)} | {_change(rec.energy_change_pct)} | "
            f"{_fmt(rec.cost_rules_median, 2)} / {_fmt(rec.cost_model_median, 2)} | {_change(rec.cost_change_pct)} | "
            f"{int(rec.n_rules_meet_comfort)}/{n} / {int(rec.n_model_meet_comfort)}/{n} | {int(rec.n_within)}/{n} |"
        )
    return lines
