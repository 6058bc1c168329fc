"""Key performance indicators (energy, comfort, COP, dampers, cost, peak demand, emissions)."""

from vavlab.kpi.comfort import ComfortBounds
from vavlab.kpi.cost import cost_kpis, load_tariff
from vavlab.kpi.metrics import COMFORT_BAND, band_deviation, compute_kpis, cop_30min, energy_kwh, tdis, zat_violation
from vavlab.kpi.ventilation import VentilationDesign

__all__ = [
    "COMFORT_BAND",
    "ComfortBounds",
    "VentilationDesign",
    "band_deviation",
    "compute_kpis",
    "cost_kpis",
    "cop_30min",
    "energy_kwh",
    "load_tariff",
    "tdis",
    "zat_violation",
]
