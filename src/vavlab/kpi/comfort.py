"""Comfort bounds: the largest occupied ZAT violation and thermal discomfort a run may have.

One definition for every layer that judges comfort against the same bar: the evaluation
protocol's checkpoint selection and "beats G36" (:mod:`vavlab.protocol`) and the
selection of a refined rule set (:mod:`vavlab.extract.refine`). The KPIs are those of
:mod:`vavlab.kpi.metrics` (``zat_violation_degC``, ``tdis_Kh_per_zone``, 23–25 °C band).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vavlab.errors import ConfigError

#: The row of the evaluation protocol every learned row is compared with: "beats G36" (seeds
#: within the comfort bounds with less energy) and the paired daily energy difference.
REFERENCE_ROW = "g36"


@dataclass(frozen=True)
class ComfortBounds:
    """Comfort constraints of checkpoint selection, of "beats G36" and of the
    refined rules' selection.

    Attributes
    ----------
    zat_max : float
        Largest occupied ZAT violation [°C·h] (``zat_violation_degC``, 23–25 °C band), 0.5.
    tdis_max : float
        Largest BOPTEST thermal discomfort [K·h/zone] (``tdis_Kh_per_zone``), 0.1.
    """

    zat_max: float = 0.5
    tdis_max: float = 0.1

    def __post_init__(self) -> None:
        if not (self.zat_max >= 0 and self.tdis_max >= 0):
            raise ConfigError(f"comfort bounds must be >= 0, got zat_max={self.zat_max}, tdis_max={self.tdis_max}")

    def met(self, zat: float, tdis: float) -> bool:
        """True when both comfort KPIs are within their bounds (NaN never meets them)."""
        return bool(zat <= self.zat_max and tdis <= self.tdis_max)

    def excess(self, zat: float, tdis: float) -> float:
        """How far outside the bounds, as the larger ratio KPI / bound (<= 1 inside; inf for NaN)."""
        ratios = [
            v / b if b > 0 else (0.0 if v <= 0 else np.inf) for v, b in ((zat, self.zat_max), (tdis, self.tdis_max))
        ]
        worst = max(ratios)
        return float(worst) if np.isfinite(worst) else float("inf")
