import numpy as np
import pandas as pd
import pytest

from vavlab.kpi import band_deviation, compute_kpis

ZONES = ("A", "B")


def _series(hours=2, step_min=5):
    n = hours * 60 // step_min
    start = pd.Timestamp("2017-07-03 09:00") + pd.Timedelta(minutes=step_min)  # a Monday, occupied
    index = pd.date_range(start, periods=n, freq=f"{step_min}min")  # stamped at the end of each record
    ts = pd.DataFrame(index=index)
    ts["dt_s"] = step_min * 60.0
    ts["occupied"] = True
    ts["operating"] = True
    ts["hvac_on"] = True
    ts["fan_power"] = 1000.0
    ts["chiller_power"] = 2000.0
    ts["chiller_load"] = 6000.0
    ts["zat:A"] = 24.0
    ts["zat:B"] = 26.0  # 1 K above the band all the time
    ts["vav_damper:A"] = 0.4
    ts["vav_damper:B"] = 0.8
    return ts


def test_band_deviation():
    np.testing.assert_allclose(band_deviation([22.0, 23.0, 24.0, 25.5]), [1.0, 0.0, 0.0, 0.5])


def test_kpis_hand_calculation():
    k = compute_kpis(_series(), ZONES, floor_area=100.0)
    # 2 h at 1 kW fan and 2 kW chiller
    assert k["energy_fan_kWh"] == pytest.approx(2.0)
    assert k["energy_chiller_kWh"] == pytest.approx(4.0)
    assert k["energy_total_kWh"] == pytest.approx(6.0)
    assert k["energy_kWh_per_m2"] == pytest.approx(0.06)
    # zone B 1 K above the band for 2 occupied hours, zone A inside: 2 K·h summed; tdis = 2/2 zones
    assert k["zat_violation_degC"] == pytest.approx(2.0)
    assert k["tdis_Kh_per_zone"] == pytest.approx(1.0)
    assert k["chiller_cop_median"] == pytest.approx(3.0)
    assert k["mean_vav_damper"] == pytest.approx(0.6)


def test_unoccupied_time_does_not_count():
    ts = _series()
    ts["occupied"] = False
    k = compute_kpis(ts, ZONES, floor_area=100.0)
    assert k["zat_violation_degC"] == 0.0 and k["tdis_Kh_per_zone"] == 0.0


def test_zat_violation_independent_of_step():
    a = compute_kpis(_series(step_min=5), ZONES, 100.0)["zat_violation_degC"]
    b = compute_kpis(_series(step_min=1), ZONES, 100.0)["zat_violation_degC"]
    assert a == pytest.approx(b)


def test_bad_floor_area():
    with pytest.raises(ValueError, match="floor_area must be > 0"):
        compute_kpis(_series(), ZONES, floor_area=0.0)


def test_operating_hours_violation_counts_start_up():
    ts = _series()
    ts["occupied"] = False  # e.g. 06:00-08:00: HVAC on, nobody in
    k = compute_kpis(ts, ZONES, floor_area=100.0)
    assert k["zat_violation_degC"] == 0.0
    assert k["zat_violation_operating_degC"] == pytest.approx(2.0)
