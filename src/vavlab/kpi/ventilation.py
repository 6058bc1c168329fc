"""ASHRAE 62.1 multiple-zone outdoor-air requirement from the zones' primary airflows.

One definition for the ventilation KPI (:func:`vavlab.kpi.metrics.ventilation_kpis`), the
Guideline 36 minimum outdoor-air setpoint (:mod:`vavlab.control.g36`) and the supervisory
ventilation floor (:mod:`vavlab.control.hybrid`). Pure functions of flows; all flows [m³/s].

ANSI/ASHRAE Standard 62.1-2019, Ventilation Rate Procedure, multiple-zone recirculating system:

- §6.2.2.1 breathing-zone outdoor airflow V_bz = R_p P_z + R_a A_z (Table 6.2.2.1 rates; the
  study's office values :data:`AREA_OA_RATE`, :data:`PEOPLE_OA_RATE`, :data:`OCCUPANT_DENSITY`,
  the same defaults as :func:`vavlab.hvac.sizing.size_plant` and the G36 controller);
- §6.2.2.2 zone air distribution effectiveness E_z (Table 6.2.2.2: ceiling supply of cool air
  1.0; ceiling supply of warm air 0.8, :func:`zone_effectiveness`), §6.2.2.3 V_oz = V_bz / E_z;
- §6.2.4.1 uncorrected outdoor air intake V_ou (with occupant diversity; taken from the plant
  design, ``design.oa_uncorrected``);
- Normative Appendix A (the multiple-zone *alternative* procedure, not the simplified procedure
  of §6.2.4.3, whose E_v is a fixed function of the diversity): primary outdoor-air fraction
  Z_pz = V_oz / V_pz, system primary airflow V_ps = Σ V_pz, average outdoor-air fraction
  X_s = V_ou / V_ps, zone ventilation efficiency E_vz = 1 + X_s − Z_pz (single-supply
  systems), system ventilation efficiency E_v = min_z E_vz = 1 + X_s − max_z Z_pz;
- §6.2.4.4 outdoor air intake V_ot = V_ou / E_v.

The time-varying requirement of a step (or record) is V_ot(t) = min(V_ou / E_v(t), V_ot,design)
with V_pz the zones' measured primary (box) flows: the dynamic reset of the Guideline 36 AHU
minimum outdoor-air setpoint, capped at the design intake (``design.oa_design_total``) that sized the system. Where the
formula has no finite positive answer (a zone with no primary flow, or E_v <= 0) the
requirement is the design intake.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from vavlab.errors import ConfigError

#: Area outdoor-air rate R_a of office space [m³/s per m²] (62.1 Table 6.2.2.1: 0.3 L/s·m²).
AREA_OA_RATE = 0.3e-3
#: People outdoor-air rate R_p of office space [m³/s per person] (62.1 Table 6.2.2.1: 2.5 L/s·person).
PEOPLE_OA_RATE = 2.5e-3
#: Default occupant density of office space [person/m²] (62.1 Table 6.2.2.1: 5 per 100 m²).
OCCUPANT_DENSITY = 0.05
#: Zone air distribution effectiveness, ceiling supply of cool air [-] (62.1 Table 6.2.2.2).
EZ_COOL = 1.0
#: Zone air distribution effectiveness, ceiling supply of warm air [-] (62.1 Table 6.2.2.2).
EZ_WARM = 0.8


def breathing_zone_oa(
    floor_area,
    area_oa_rate: float = AREA_OA_RATE,
    people_oa_rate: float = PEOPLE_OA_RATE,
    occupant_density: float = OCCUPANT_DENSITY,
) -> np.ndarray:
    """Breathing-zone outdoor airflow V_bz = R_p P_z + R_a A_z of each zone [m³/s] (62.1 §6.2.2.1),
    with the design population P_z = ``occupant_density`` · A_z; ``floor_area`` [m²] per zone."""
    area = np.asarray(floor_area, dtype=float)
    return people_oa_rate * occupant_density * area + area_oa_rate * area


def zone_effectiveness(t_supply, t_zone) -> np.ndarray:
    """E_z [-] (62.1 Table 6.2.2.2, ceiling supply): 1.0 when the supply air is not warmer than the
    zone (cool air), 0.8 otherwise (warm air); the rule Guideline 36 applies per zone."""
    return np.where(np.asarray(t_supply, dtype=float) <= np.asarray(t_zone, dtype=float), EZ_COOL, EZ_WARM)


def system_oa_requirement(
    v_bz: Sequence[float],
    e_z: Sequence[float],
    v_pz: Sequence[float],
    v_ou: float,
    v_ot_design: float,
) -> float:
    """V_ot(t) = min(V_ou / E_v, V_ot,design) of one instant [m³/s] (module docstring).

    ``v_bz``, ``e_z``, ``v_pz``: one value per zone (breathing-zone outdoor air [m³/s], zone air
    distribution effectiveness [-], zone primary airflow [m³/s]); ``v_ou``: the uncorrected
    intake [m³/s]; ``v_ot_design``: the design intake, the cap [m³/s]. Plain floats, for the
    controllers' per-step use; :func:`oa_requirement` is the same over many records.
    """
    v_ps = 0.0
    z_max = 0.0
    for i in range(len(v_bz)):
        vpz = float(v_pz[i])
        if not vpz > 0.0:
            return float(v_ot_design)
        v_ps += vpz
        z = float(v_bz[i]) / float(e_z[i]) / vpz
        if z > z_max:
            z_max = z
    if not v_ps > 0.0:
        return float(v_ot_design)
    e_v = 1.0 + float(v_ou) / v_ps - z_max
    if not e_v > 0.0:
        return float(v_ot_design)
    return min(float(v_ou) / e_v, float(v_ot_design))


def anticipated_oa_requirement(
    v_bz: Sequence[float],
    e_z: Sequence[float],
    v_pz_measured: Sequence[float],
    v_pz_commanded: Sequence[float],
    v_ou: float,
    v_ot_design: float,
) -> float:
    """The larger :func:`system_oa_requirement` of the measured zone primary flows (the last
    step's) and of the flows the boxes are commanded for the coming step [m³/s]: a controller
    that acts on the measured flows alone is one step late when the box flows fall (Z_pz rises
    faster than it sees)."""
    return max(
        system_oa_requirement(v_bz, e_z, v_pz_measured, v_ou, v_ot_design),
        system_oa_requirement(v_bz, e_z, v_pz_commanded, v_ou, v_ot_design),
    )


def oa_requirement(v_bz, e_z, v_pz, v_ou: float, v_ot_design: float) -> np.ndarray:
    """:func:`system_oa_requirement` of many records at once [m³/s].

    ``v_bz``: (n_zones,); ``e_z``: (n_zones,) or (n_records, n_zones); ``v_pz``:
    (n_records, n_zones). Returns (n_records,).
    """
    vbz = np.asarray(v_bz, dtype=float)
    vpz = np.atleast_2d(np.asarray(v_pz, dtype=float))
    ez = np.broadcast_to(np.asarray(e_z, dtype=float), vpz.shape)
    ok = np.all(vpz > 0.0, axis=1)
    safe = np.where(vpz > 0.0, vpz, 1.0)
    z_max = np.max(vbz / ez / safe, axis=1)
    v_ps = safe.sum(axis=1)
    e_v = 1.0 + v_ou / v_ps - z_max
    ok &= e_v > 0.0
    v_ot = np.where(ok, v_ou / np.where(ok, e_v, 1.0), v_ot_design)
    return np.minimum(v_ot, v_ot_design)


@dataclass(frozen=True)
class VentilationDesign:
    """The design values the 62.1 requirement of a run needs (module docstring).

    Attributes
    ----------
    zones : tuple of str
        Zone names, in the order of ``breathing_zone_oa``.
    breathing_zone_oa : tuple of float
        V_bz of each zone [m³/s] (:func:`breathing_zone_oa`).
    uncorrected : float
        V_ou [m³/s].
    design_total : float
        V_ot,design [m³/s], the cap of the time-varying requirement.
    """

    zones: tuple[str, ...]
    breathing_zone_oa: tuple[float, ...]
    uncorrected: float
    design_total: float

    def __post_init__(self) -> None:
        if len(self.zones) != len(self.breathing_zone_oa) or not self.zones:
            raise ConfigError(
                f"need one breathing-zone outdoor airflow per zone, got {len(self.breathing_zone_oa)} for "
                f"{len(self.zones)} zones"
            )
        values = [*self.breathing_zone_oa, self.uncorrected, self.design_total]
        if not all(np.isfinite(v) and v > 0 for v in values):
            raise ConfigError(
                f"the ventilation design flows must be finite and > 0 m³/s, got V_bz {list(self.breathing_zone_oa)}, "
                f"V_ou {self.uncorrected}, V_ot {self.design_total}. Fix: check the plant design's floor areas and "
                "outdoor-air rates"
            )

    @classmethod
    def of(
        cls,
        design: Any,
        area_oa_rate: float = AREA_OA_RATE,
        people_oa_rate: float = PEOPLE_OA_RATE,
        occupant_density: float = OCCUPANT_DENSITY,
    ) -> VentilationDesign:
        """From a plant design (:class:`vavlab.hvac.design.PlantDesign`: its ``zones``,
        ``floor_area``, ``oa_uncorrected`` and ``oa_design_total``) and the 62.1 rates."""
        v_bz = breathing_zone_oa(design.floor_area, area_oa_rate, people_oa_rate, occupant_density)
        return cls(
            tuple(str(z) for z in design.zones),
            tuple(float(v) for v in v_bz),
            float(design.oa_uncorrected),
            float(design.oa_design_total),
        )

    def columns(self) -> list[str]:
        """The record columns :meth:`requirement` reads."""
        cols = ["supply_air_temperature"]
        for z in self.zones:
            cols += [f"zone_volume_flow_mean:{z}", f"zat:{z}"]
        return cols

    def requirement(self, ts: pd.DataFrame) -> np.ndarray:
        """V_ot(t) of each record [m³/s]: the zones' record-mean primary flows
        (``zone_volume_flow_mean:<zone>``) and E_z from the supply air and zone temperatures."""
        missing = [c for c in self.columns() if c not in ts.columns]
        if missing:
            raise ConfigError(
                f"the time series lacks {missing} for the 62.1 requirement. Fix: record it with "
                "vavlab.env.loop.evaluate (the recorder writes the zone-step mean flows)"
            )
        v_pz = ts[[f"zone_volume_flow_mean:{z}" for z in self.zones]].to_numpy(dtype=float)
        t_zone = ts[[f"zat:{z}" for z in self.zones]].to_numpy(dtype=float)
        e_z = zone_effectiveness(ts["supply_air_temperature"].to_numpy(dtype=float)[:, None], t_zone)
        return oa_requirement(self.breathing_zone_oa, e_z, v_pz, self.uncorrected, self.design_total)


__all__ = [
    "VentilationDesign",
    "anticipated_oa_requirement",
    "AREA_OA_RATE",
    "EZ_COOL",
    "EZ_WARM",
    "OCCUPANT_DENSITY",
    "PEOPLE_OA_RATE",
    "breathing_zone_oa",
    "oa_requirement",
    "system_oa_requirement",
    "zone_effectiveness",
]
