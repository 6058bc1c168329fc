"""Checkpoint selection on the validation period (fixed before any test number is seen).

Every checkpoint of a training run (``checkpoints/ep_NNN/model.zip``, one per training
episode; or every k-th, the last always included) is deployed deterministically on the
validation period. The selected checkpoint is

1. among the checkpoints that meet the comfort bounds on validation (occupied ZAT violation
   ``<= zat_max`` °C·h and ``tdis <= tdis_max`` K·h/zone, :class:`ComfortBounds`), the one
   with the lowest validation energy (``energy_total_kWh``), or the lowest validation cost
   (``cost_total``: energy cost + demand charge, :mod:`vavlab.kpi.cost`) with
   ``objective="cost"``;
2. if none meets them, the one with the smallest comfort excess (the larger of zat / zat_max
   and tdis / tdis_max), then the lower energy (or cost); the selection is then marked infeasible.

Ties go to the earlier checkpoint. Checkpoints whose validation failed (no KPIs) take no part.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vavlab.errors import ConfigError, InputError
from vavlab.kpi.comfort import ComfortBounds

ENERGY = "energy_total_kWh"
COST = "cost_total"
ZAT = "zat_violation_degC"
TDIS = "tdis_Kh_per_zone"
#: The KPI each selection objective minimises.
OBJECTIVE_KPIS = {"energy": ENERGY, "cost": COST}


def check_objective(objective: str) -> str:
    """``objective`` if it is one of :data:`OBJECTIVE_KPIS` (ConfigError naming them otherwise)."""
    if objective not in OBJECTIVE_KPIS:
        raise ConfigError(
            f"objective {objective!r} is not one of {', '.join(OBJECTIVE_KPIS)}. Fix: e.g. --objective cost"
        )
    return objective


def select_checkpoint(
    candidates: Sequence[Mapping[str, Any]], *, comfort: ComfortBounds | None = None, objective: str = "energy"
) -> dict[str, Any]:
    """The validation-best checkpoint of ``candidates`` (see the module docstring).

    Parameters
    ----------
    candidates : sequence of mappings
        One per checkpoint: ``checkpoint`` (episode number) and its validation KPIs
        ``energy_total_kWh`` (or ``cost_total`` with the cost objective), ``zat_violation_degC``,
        ``tdis_Kh_per_zone`` (NaN or missing: failed).
    comfort : ComfortBounds, optional
        Default 0.5 °C·h and 0.1 K·h/zone.
    objective : str
        ``"energy"`` (default) or ``"cost"``: the KPI minimised (:data:`OBJECTIVE_KPIS`).

    Returns
    -------
    dict
        ``checkpoint``, ``feasible`` (it meets the bounds), ``n_candidates`` (with KPIs),
        ``n_feasible`` and its three validation KPIs (the objective's, the ZAT violation and
        tdis); with the cost objective also ``objective`` and ``energy_total_kWh`` when given.

    Raises
    ------
    ValueError
        No candidate has validation KPIs.
    """
    comfort = comfort or ComfortBounds()
    key = OBJECTIVE_KPIS[check_objective(objective)]
    usable = []
    by_checkpoint: dict[int, Mapping[str, Any]] = {}
    for c in candidates:
        vals = [float(c.get(k, np.nan)) for k in (key, ZAT, TDIS)]
        if all(np.isfinite(vals)):
            usable.append((int(c["checkpoint"]), *vals))
            by_checkpoint[int(c["checkpoint"])] = c
    if not usable:
        raise InputError("no checkpoint has validation KPIs (all validation runs failed)")
    feasible = [u for u in usable if comfort.met(u[2], u[3])]
    if feasible:
        best = min(feasible, key=lambda u: (u[1], u[0]))
    else:
        best = min(usable, key=lambda u: (comfort.excess(u[2], u[3]), u[1], u[0]))
    out: dict[str, Any] = {
        "checkpoint": best[0],
        "feasible": bool(feasible),
        "n_candidates": len(usable),
        "n_feasible": len(feasible),
        key: best[1],
        ZAT: best[2],
        TDIS: best[3],
    }
    if objective != "energy":
        out["objective"] = objective
        chosen = by_checkpoint[int(best[0])]
        if ENERGY in chosen:
            out[ENERGY] = float(chosen[ENERGY])
    return out


def checkpoints_to_validate(episodes: Sequence[int], *, every: int = 1) -> list[int]:
    """Every ``every``-th of the checkpoint ``episodes`` (sorted), counted from the last, which is
    always kept; checkpoint 0 (the policy before any online episode) is always kept too."""
    if int(every) != every or every < 1:
        raise ConfigError(f"select_every must be an integer >= 1, got {every}")
    eps = sorted(set(int(e) for e in episodes))
    picked = set(eps[::-1][:: int(every)])
    if 0 in eps:
        picked.add(0)
    return sorted(picked)
