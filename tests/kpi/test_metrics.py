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


def test_fan_share_humidity_and_ventilation_kpis_hand_calculation():
    ts = _series()  # 2 h occupied, 24 records of 5 min
    ts["outdoor_pressure"] = 101325.0
    ts["zone_w:A"] = 0.0105  # at 24 °C: p_w = 101325 x 0.0105/0.632445 = 1682.2 Pa
    ts["zone_w:B"] = np.where(np.arange(len(ts)) < 6, 0.0140, 0.0090)  # 26 °C: humid for 30 min
    k = compute_kpis(ts, ZONES, floor_area=100.0)
    assert k["fan_share"] == pytest.approx(1.0 / 3.0, rel=1e-12)
    # ASHRAE HoF 2017 ch. 1 Table 3: p_ws = 2.9852 kPa at 24 °C, 3.3629 kPa at 26 °C
    rh_a = 100 * 1682.22 / 2985.2
    rh_b_humid = 100 * 101325 * 0.014 / 0.635945 / 3362.9
    rh_b_dry = 100 * 101325 * 0.009 / 0.630945 / 3362.9
    assert k["occupied_rh_max_pct"] == pytest.approx(rh_b_humid, abs=0.05)
    assert k["occupied_rh_mean_pct"] == pytest.approx((24 * rh_a + 6 * rh_b_humid + 18 * rh_b_dry) / 48, abs=0.05)
    # only zone B is above 60 % (66 %), for 0.5 h: 0.25 h per zone
    assert rh_b_humid > 60 > max(rh_a, rh_b_dry)
    assert k["rh_above_60_h_per_zone"] == pytest.approx(0.25, rel=1e-12)
    # without a ventilation design or humidity columns the KPIs are NaN, not invented
    k0 = compute_kpis(_series(), ZONES, floor_area=100.0)
    assert np.isnan(k0["ventilation_deficit_share"]) and np.isnan(k0["occupied_rh_mean_pct"])


def test_ventilation_kpis_against_the_62_1_requirement_by_hand():
    """Four occupied records of 5 min: V_bz A = 0.04, B = 0.02 m³/s, V_ou = 0.05, V_ot,design 0.1.

    r0: V_pz 0.4 / 0.1, cool supply: Z 0.1 / 0.2, X_s = 0.1, E_v = 0.9, V_ot = 0.05/0.9 = 0.05556;
        OA mean 0.0550 (>= 0.98 x 0.05556 = 0.05444): met, deficit 0.00056 x 300 s.
    r1: V_pz 0.2 / 0.05: Z_B 0.4, X_s 0.2, E_v 0.8, V_ot 0.0625; the sampled OA 0.07 is above,
        the record mean 0.06 below 0.98 x 0.0625 = 0.06125: short, deficit 0.0025 x 300.
    r2: as r0 with warm supply (E_z 0.8): Z_B 0.25, E_v 0.85, V_ot 0.058824; OA 0.06: met.
    r3: zone B without primary flow: the design intake 0.1; OA 0.08: short, deficit 0.02 x 300.
    """
    from vavlab.kpi.ventilation import VentilationDesign

    ts = _series(hours=1)[:4]
    ts["supply_air_temperature"] = [13.0, 13.0, 30.0, 13.0]
    ts["zone_volume_flow_mean:A"] = [0.4, 0.2, 0.4, 0.3]
    ts["zone_volume_flow_mean:B"] = [0.1, 0.05, 0.1, 0.0]
    ts["outdoor_air_volume_flow_mean"] = [0.055, 0.06, 0.06, 0.08]
    ts["outdoor_air_volume_flow"] = [0.055, 0.07, 0.06, 0.08]  # the sample at the record's end
    vent = VentilationDesign(ZONES, (0.04, 0.02), 0.05, 0.1)
    np.testing.assert_allclose(vent.requirement(ts), [0.05 / 0.9, 0.0625, 0.05 / 0.85, 0.1], rtol=1e-12)
    k = compute_kpis(ts, ZONES, floor_area=100.0, ventilation=vent)
    assert k["ventilation_deficit_share"] == pytest.approx(0.5, rel=1e-12)
    deficit = (0.05 / 0.9 - 0.055 + 0.0025 + 0.02) * 300.0
    assert k["ventilation_deficit_m3"] == pytest.approx(deficit, rel=1e-9)


def test_ventilation_design_of_a_plant_design():
    """V_bz = (2.5e-3 x 0.05 + 0.3e-3) A = 4.25e-4 A m³/s (62.1 Table 6.2.2.1 office)."""
    from types import SimpleNamespace

    from vavlab.kpi.ventilation import VentilationDesign

    d = SimpleNamespace(zones=("A", "B"), floor_area=np.array([100.0, 50.0]), oa_uncorrected=0.05, oa_design_total=0.07)
    v = VentilationDesign.of(d)
    assert v.breathing_zone_oa == pytest.approx((0.0425, 0.02125), rel=1e-12)
    with pytest.raises(Exception, match="finite and > 0"):
        VentilationDesign(("A",), (0.0,), 0.05, 0.07)


def test_occupied_in_band_share_by_hand():
    from vavlab.kpi.metrics import in_band_share

    # 4 records: 3 occupied (300 s, 300 s, 600 s), one unoccupied at 30 °C (does not count).
    ts = pd.DataFrame(
        {
            "dt_s": [300.0, 300.0, 600.0, 300.0],
            "occupied": [True, True, True, False],
            "zat:A": [24.0, 25.0, 25.5, 30.0],  # in, in (the edge), out
            "zat:B": [22.9, 23.0, 24.0, 30.0],  # out, in, in
        }
    )
    # A: (300 + 300) / 1200 = 0.5; B: (300 + 600) / 1200 = 0.75; mean 0.625
    assert in_band_share(ts, ["A", "B"]) == pytest.approx(0.625)
    assert np.isnan(in_band_share(ts.assign(occupied=False), ["A", "B"]))


def test_chiller_outside_data_share_by_hand():
    """8 records of 5 min, chiller on in 6 of them (records 2–7); data 4.44–15.56 °C leaving water,
    29.44–48.89 °C outdoor. Outside: record 2 (SWT 4.0 < 4.44), record 4 (outdoor 25 < 29.44),
    record 5 (both); records 3, 6, 7 inside (15.56 and 29.44 exactly on the limits count as
    inside); records 0–1 off with an outside point are not counted. Shares: 3/6, chw 2/6,
    condenser 2/6."""
    from vavlab.kpi.metrics import chiller_data_kpis

    ts = _series(hours=1)[:8].copy()
    ts["chiller_power"] = [0.0, 0.0, 500.0, 500.0, 500.0, 500.0, 500.0, 500.0]
    ts["chw_supply_temperature"] = [3.0, 20.0, 4.0, 15.56, 10.0, 16.0, 6.0, 12.0]
    ts["outdoor_drybulb"] = [20.0, 20.0, 32.0, 33.0, 25.0, 25.0, 29.44, 35.0]
    limits = (4.44, 15.56, 29.44, 48.89)
    k = compute_kpis(ts, ZONES, floor_area=100.0, chiller_data_limits=limits)
    assert k["chiller_outside_data_share"] == pytest.approx(3 / 6, rel=1e-12)
    assert k["chiller_chw_outside_data_share"] == pytest.approx(2 / 6, rel=1e-12)
    assert k["chiller_condenser_outside_data_share"] == pytest.approx(2 / 6, rel=1e-12)
    # records weigh with their length: record 2 lasting 10 times longer -> 12/15 outside
    ts2 = ts.copy()
    ts2["dt_s"] = [300.0, 300.0, 3000.0, 300.0, 300.0, 300.0, 300.0, 300.0]
    k2 = chiller_data_kpis(ts2, limits)
    assert k2["chiller_outside_data_share"] == pytest.approx((3000 + 600) / (3000 + 5 * 300), rel=1e-12)
    # no limits, no chiller operation or no columns: NaN, not 0
    assert np.isnan(compute_kpis(ts, ZONES, floor_area=100.0)["chiller_outside_data_share"])
    off = ts.assign(chiller_power=0.0)
    assert np.isnan(
        compute_kpis(off, ZONES, floor_area=100.0, chiller_data_limits=limits)["chiller_outside_data_share"]
    )
    assert np.isnan(
        compute_kpis(_series(), ZONES, floor_area=100.0, chiller_data_limits=limits)["chiller_outside_data_share"]
    )
    with pytest.raises(ValueError, match="x_min <= x_max"):
        compute_kpis(ts, ZONES, floor_area=100.0, chiller_data_limits=(15.56, 4.44, 29.44, 48.89))
