"""Validation: the generated small office against the DOE reference model (system.md §2).

Both models are prepared the same way (run period July 2017, 12 steps/h, standard time,
holidays dropped) and driven through :class:`vavlab.energyplus.cosim.CoSimulation` with
the same ideal-loads schedule, 0.3 kg/s per zone at 13 °C on weekdays 06:00-19:00, then
run free-floating (no supply at all) with Chicago O'Hare TMY3 weather.

Tolerances (the project's acceptance targets, never loosened): occupied-hour (weekdays
08-19) mean zone temperature within 0.3 K, sensible cooling energy within 5 %,
free-floating zone temperature RMSE within 0.5 K. Run ``pytest -s`` to see the numbers.
"""

from __future__ import annotations

import numpy as np
import pytest
from building_testutils import (
    REFERENCE_IDF,
    SUPPLY_FLOW,
    SUPPLY_T,
    read_series,
    scheduled_supply,
)

from shared_testutils import require_file
from vavlab.building.prepare import prepare_model
from vavlab.building.small_office import small_office_idf
from vavlab.energyplus.cosim import CoSimulation
from vavlab.energyplus.install import default_weather_path
from vavlab.energyplus.runner import run_energyplus

pytestmark = pytest.mark.slow


def cp_moist_air(w):
    """Specific heat of moist air per kg dry air [J/kg·K] (EnergyPlus PsyCpAirFnW)."""
    return 1.00484e3 + 1.85895e3 * w


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    require_file(REFERENCE_IDF, "reference model")  # skip without ../shared; fail in CI
    root = tmp_path_factory.mktemp("validation")
    models = {
        "reference": prepare_model(REFERENCE_IDF, root / "reference.idf"),
        "generated": prepare_model(small_office_idf(), root / "generated.idf"),
    }
    assert models["reference"].zones == models["generated"].zones
    out = {}
    for name, model in models.items():
        sim = CoSimulation(model.idf_path, default_weather_path(), root / f"{name}_supplied", zones=model.zones)
        try:
            sim.run(scheduled_supply)
        finally:
            sim.close()
        run_energyplus(model.idf_path, default_weather_path(), root / f"{name}_free")
        sql, free = root / f"{name}_supplied" / "eplusout.sql", root / f"{name}_free" / "eplusout.sql"
        out[name] = {
            "T": read_series(sql, "Zone Mean Air Temperature"),
            "Q": read_series(sql, "Zone Ideal Loads Supply Air Sensible Cooling Energy"),
            "m": read_series(sql, "Zone Ideal Loads Supply Air Mass Flow Rate"),
            "w": read_series(sql, "Zone Air Humidity Ratio"),
            "T_free": read_series(free, "Zone Mean Air Temperature"),
            "Q_free": read_series(free, "Zone Ideal Loads Supply Air Total Cooling Energy"),
        }
    return models["reference"].zones, out


def _metrics(res: dict, zone: str) -> dict[str, float]:
    t = res["T"][zone.upper()]
    occupied = t["weekday"] & (t["hour"] > 8.0) & (t["hour"] <= 19.0)  # steps ending in (8, 19]
    q = res["Q"][f"{zone} Ideal Loads".upper()]["value"]
    return {"T_occ": float(t["value"][occupied].mean()), "Q_kWh": float(q.sum() / 3.6e6)}


def test_supply_was_delivered_as_scheduled(results):
    """EnergyPlus's sensible cooling equals m·cp·(T_zone - T_supply)·dt within 2 %."""
    zones, out = results
    for res in out.values():
        for zone in zones:
            t, m = res["T"][zone.upper()], res["m"][f"{zone} Ideal Loads".upper()]
            cp = cp_moist_air(res["w"][zone.upper()]["value"])
            on = m["value"] > 0
            # 13 h x 21 weekdays (July 2017, holidays dropped) x 12 steps/h
            assert on.sum() == 13 * 21 * 12
            assert np.allclose(m["value"][on], SUPPLY_FLOW)
            dt_s = 3600.0 / 12
            q_hand = np.sum(SUPPLY_FLOW * cp[on] * (t["value"][on] - SUPPLY_T) * dt_s) / 3.6e6
            assert _metrics(res, zone)["Q_kWh"] == pytest.approx(q_hand, rel=0.02)


def test_generated_model_matches_the_reference(results):
    zones, out = results
    print("\nzone            T_occ ref  gen   diff[K] | Q_sens ref   gen [kWh]  diff | free-floating RMSE[K] bias[K]")
    failures = []
    for zone in zones:
        ref, gen = _metrics(out["reference"], zone), _metrics(out["generated"], zone)
        t_ref = out["reference"]["T_free"][zone.upper()]["value"]
        t_gen = out["generated"]["T_free"][zone.upper()]["value"]
        rmse = float(np.sqrt(np.mean((t_gen - t_ref) ** 2)))
        d_t = gen["T_occ"] - ref["T_occ"]
        d_q = gen["Q_kWh"] / ref["Q_kWh"] - 1.0
        print(
            f"{zone:15s} {ref['T_occ']:6.2f} {gen['T_occ']:6.2f} {d_t:+7.3f} | "
            f"{ref['Q_kWh']:7.1f} {gen['Q_kWh']:7.1f} {100 * d_q:+6.2f}% | "
            f"{rmse:6.3f} {np.mean(t_gen - t_ref):+6.3f}"
        )
        if abs(d_t) > 0.3:
            failures.append(f"{zone}: occupied mean temperature differs by {d_t:+.3f} K (> 0.3)")
        if abs(d_q) > 0.05:
            failures.append(f"{zone}: sensible cooling differs by {100 * d_q:+.2f} % (> 5 %)")
        if rmse > 0.5:
            failures.append(f"{zone}: free-floating RMSE {rmse:.3f} K (> 0.5)")
    assert not failures, "; ".join(failures)


def test_free_floating_runs_cover_the_month_without_supply(results):
    """Without actuators the ideal loads (no thermostat) supply nothing."""
    zones, out = results
    for res in out.values():
        assert len(res["T_free"][zones[0].upper()]["value"]) == 31 * 24 * 12
        for zone in zones:
            assert np.all(res["Q_free"][f"{zone} Ideal Loads".upper()]["value"] == 0.0)
