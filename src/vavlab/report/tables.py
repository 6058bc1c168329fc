"""Tables 4–6 of the study beside the paper's values, as DataFrames, Markdown and HTML.

- Table 4: accuracy of the three trees on the DRL deployment data (MAE, MSE, RMSE per action).
- Table 5: electric energy per controller (fan, chiller, total) [kWh].
- Table 6: ZAT violations [°C·h] (occupied hours; also HVAC operating hours), BOPTEST ``tdis``
  [K·h/zone], energy per floor area [kWh/m²], fan share of HVAC electricity [%], occupied zone
  RH mean / maximum [%] and hours above 60 % RH [h/zone], share of occupied time with outdoor
  air below the 62.1 requirement V_ot(t) [%] and the deficit [m³] (:mod:`vavlab.kpi.metrics`,
  :mod:`vavlab.kpi.ventilation`).

Paper columns are prefixed ``paper_``; a controller the paper does not have (the refined
rules) has NaN there.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from vavlab.errors import InputError
from vavlab.report.paper import PAPER_FLOOR_AREA_M2, PAPER_KPIS, PAPER_RULE_COUNTS, PAPER_TREE_METRICS

#: Display names of the controllers (keys of the study's result folders).
LABELS = {
    "a2006": "A2006",
    "g36": "G36",
    "reference": "Reference rule",
    "search": "Search (CMA-ES rule)",
    "drl": "DRL",
    "rules": "RE",
    "rules_refined": "RE (refined)",
    "drl_vavlab": "DRL (vavlab preset)",
    "rules_vavlab": "RE (vavlab preset)",
}

#: Names of the controllers in the summary's headline table (the study's DRL is the paper preset).
HEADLINE_LABELS = {
    "a2006": "A2006",
    "g36": "G36",
    "reference": "Reference rule",
    "search": "Search (CMA-ES rule)",
    "drl": "DRL paper preset",
    "rules": "RE",
    "rules_refined": "RE refined",
    "drl_vavlab": "DRL vavlab preset",
    "rules_vavlab": "RE vavlab preset",
}

ACTION_NAMES = {
    "swt": "Supply water temperature [°C]",
    "damper": "Economizer damper position [-]",
    "valve": "Chiller (cooling) valve position [-]",
}


def table4(metrics: pd.DataFrame) -> pd.DataFrame:
    """Table 4 from extract's ``tree_metrics.csv`` (one row per action).

    vavlab's MAE/MSE/RMSE are those of the rules on the DRL deployment decisions they were
    fitted on (``teacher_data_*``, else ``fit_*``) — what the paper's Table 4 reports; the
    out-of-fold ``cv_rmse`` (whole days left out) is added as the honest generalisation error.
    """
    need = {"action", "depth", "n_leaves"}
    if not need <= set(metrics.columns):
        raise InputError(
            f"tree metrics lack columns {sorted(need - set(metrics.columns))}. "
            "Fix: pass the tree_metrics.csv written by vavlab.extract.extract"
        )
    rows = []
    for _, m in metrics.iterrows():
        a = str(m["action"])
        src = (
            "teacher_data"
            if "teacher_data_mae" in metrics.columns and not pd.isna(m.get("teacher_data_mae"))
            else "fit"
        )
        p = PAPER_TREE_METRICS.get(a, {})
        rows.append(
            {
                "action": ACTION_NAMES.get(a, a),
                "key": a,
                "depth": int(m["depth"]),
                "rules": int(m["n_leaves"]),
                "MAE": float(m[f"{src}_mae"]),
                "MSE": float(m[f"{src}_mse"]),
                "RMSE": float(m[f"{src}_rmse"]),
                "CV_RMSE": float(m["cv_rmse"]) if "cv_rmse" in m else math.nan,
                "paper_rules": PAPER_RULE_COUNTS.get(a, math.nan),
                "paper_MAE": p.get("mae", math.nan),
                "paper_MSE": p.get("mse", math.nan),
                "paper_RMSE": p.get("rmse", math.nan),
            }
        )
    return pd.DataFrame(rows)


def _paper(key: str, name: str) -> float:
    return PAPER_KPIS.get(key, {}).get(name, math.nan)


def table5(kpis: Mapping[str, Mapping[str, float]]) -> pd.DataFrame:
    """Table 5: energy per controller [kWh] beside the paper's, and the change vs A2006 [%]."""
    base = kpis.get("a2006", {}).get("energy_total_kWh", math.nan)
    rows = []
    for key, k in kpis.items():
        total = float(k["energy_total_kWh"])
        p_total = _paper(key, "energy_total_kWh")
        rows.append(
            {
                "controller": LABELS.get(key, key),
                "key": key,
                "fan_kWh": float(k["energy_fan_kWh"]),
                "chiller_kWh": float(k["energy_chiller_kWh"]),
                "total_kWh": total,
                "vs_A2006_pct": 100.0 * (total - base) / base if base and math.isfinite(base) else math.nan,
                "paper_fan_kWh": _paper(key, "energy_fan_kWh"),
                "paper_chiller_kWh": _paper(key, "energy_chiller_kWh"),
                "paper_total_kWh": p_total,
                "paper_vs_A2006_pct": 100.0
                * (p_total - PAPER_KPIS["a2006"]["energy_total_kWh"])
                / PAPER_KPIS["a2006"]["energy_total_kWh"]
                if math.isfinite(p_total)
                else math.nan,
            }
        )
    return pd.DataFrame(rows)


def table6(kpis: Mapping[str, Mapping[str, float]]) -> pd.DataFrame:
    """Table 6: ZAT violations [°C·h], tdis [K·h/zone], energy per floor area [kWh/m²] beside the
    paper's, and the humidity, ventilation and fan-share KPIs (module docstring)."""
    rows = []
    for key, k in kpis.items():
        p_total = _paper(key, "energy_total_kWh")
        rows.append(
            {
                "controller": LABELS.get(key, key),
                "key": key,
                "zat_violation_degC": float(k["zat_violation_degC"]),
                # the same over HVAC operating hours (06–19 h, with the start-up), when the KPI exists
                "zat_violation_operating_degC": float(k.get("zat_violation_operating_degC", math.nan)),
                "tdis_Kh_per_zone": float(k["tdis_Kh_per_zone"]),
                "kWh_per_m2": float(k["energy_kWh_per_m2"]),
                "chiller_cop_median": float(k.get("chiller_cop_median", math.nan)),
                "mean_vav_damper": float(k.get("mean_vav_damper", math.nan)),
                # the price of a saving: fan share, indoor humidity and ventilation (NaN when absent)
                "fan_share_pct": 100.0 * float(k.get("fan_share", math.nan)),
                "rh_mean_pct": float(k.get("occupied_rh_mean_pct", math.nan)),
                "rh_max_pct": float(k.get("occupied_rh_max_pct", math.nan)),
                "rh_above_60_h_per_zone": float(k.get("rh_above_60_h_per_zone", math.nan)),
                "oa_below_Vot_pct": 100.0 * float(k.get("ventilation_deficit_share", math.nan)),
                "oa_deficit_m3": float(k.get("ventilation_deficit_m3", math.nan)),
                "paper_zat_violation_degC": _paper(key, "zat_violation_degC"),
                "paper_kWh_per_m2": p_total / PAPER_FLOOR_AREA_M2 if math.isfinite(p_total) else math.nan,
            }
        )
    return pd.DataFrame(rows)


def headline(
    kpis: Mapping[str, Mapping[str, float]],
    *,
    n_seeds: int = 1,
    extra: Sequence[Mapping[str, Any]] = (),
    spreads: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """The summary's headline table: one row per controller of the study, then ``extra`` rows.

    Columns: ``controller``, ``key``, ``kWh`` (total electric energy), ``kWh spread`` (over the
    seeds: ``spreads[key]`` for the study's rows, an extra row's ``spread``; "–" for one run), ``vs G36 [%]`` (+ = more
    energy than G36), ``ZAT [°C·h]`` (occupied ZAT violation), ``tdis [K·h/zone]``,
    ``OA < V_ot(t) [%]`` (ventilation deficit share of occupied time: below the 62.1 requirement
    V_ot(t) of the zones' flows, :mod:`vavlab.kpi.metrics`). The study's rows compare
    with the study's G36; each ``extra`` row (:func:`vavlab.report.heldout.learned_rows`: keys
    ``row``, ``label``, ``energy_total_kWh``, ``g36_kWh``, ``zat_violation_degC``,
    ``tdis_Kh_per_zone``, ``ventilation_deficit_share``) with its own ``g36_kWh`` (the protocol's
    G36 on the same period). With ``n_seeds`` > 1 the learned rows are medians over the seeds.
    """
    g36 = float(kpis["g36"]["energy_total_kWh"]) if "g36" in kpis else math.nan

    def row(key: str, label: str, k: Mapping[str, Any], ref: float, spread: str) -> dict[str, Any]:
        e = float(k["energy_total_kWh"])
        return {
            "controller": label,
            "key": key,
            "kWh": e,
            "kWh spread": spread,
            "vs G36 [%]": 100.0 * (e - ref) / ref if ref and math.isfinite(ref) else math.nan,
            "ZAT [°C·h]": float(k.get("zat_violation_degC", math.nan)),
            "tdis [K·h/zone]": float(k.get("tdis_Kh_per_zone", math.nan)),
            "OA < V_ot(t) [%]": 100.0 * float(k.get("ventilation_deficit_share", math.nan)),
        }

    rows = []
    for key, k in kpis.items():
        label = HEADLINE_LABELS.get(key, LABELS.get(key, key))
        if n_seeds > 1 and key in ("drl", "rules", "rules_refined"):
            label += f" (median of {n_seeds} seeds)"
        rows.append(row(key, label, k, g36, (spreads or {}).get(key, "–")))
    for x in extra:
        rows.append(row(f"protocol:{x['row']}", str(x["label"]), x, float(x["g36_kWh"]), str(x.get("spread", "–"))))
    return pd.DataFrame(rows)


def _fmt(value: object, digits: int) -> str:
    if isinstance(value, (float, np.floating)):
        return "–" if not math.isfinite(float(value)) else f"{float(value):.{digits}f}"
    return str(value)


def to_markdown(frame: pd.DataFrame, digits: int = 2, drop: tuple[str, ...] = ("key",)) -> str:
    """GitHub Markdown table (no extra dependency); NaN as an en dash."""
    df = frame.drop(columns=[c for c in drop if c in frame.columns])
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    sep = "|" + "|".join("---" for _ in df.columns) + "|"
    body = ["| " + " | ".join(_fmt(v, digits) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, sep, *body]) + "\n"


def to_html(frame: pd.DataFrame, digits: int = 2, drop: tuple[str, ...] = ("key",)) -> str:
    """HTML table; NaN as an en dash; column names may break after an underscore (``<wbr>``)."""
    df = frame.drop(columns=[c for c in drop if c in frame.columns])
    text = df.to_html(index=False, na_rep="–", float_format=lambda v: f"{v:.{digits}f}", border=0, classes="kpi")
    return re.sub(r"<th>(.*?)</th>", lambda m: "<th>" + m.group(1).replace("_", "_<wbr>") + "</th>", text)
