import math
from pathlib import Path

import pytest

from shared_testutils import require_file
from vavlab.hvac.chiller import (
    CARRIER_30RB100,
    CURVE_SETS,
    DEFAULT_CHILLER,
    DEFAULT_CURVES,
    TRANE_CGAM20,
    X_RANGE,
    Chiller,
    chiller_available_capacity,
    chiller_curve_set,
    chiller_power,
    data_limits,
    read_chiller_from_idf,
)

CAP = 38763.7


def _datasets_file():
    try:
        from vavlab.energyplus.install import datasets_dir

        path = datasets_dir() / "AirCooledChiller.idf"
    except Exception:  # EnergyPlus wheel missing
        return None
    return path if path.is_file() else None


def test_embedded_curves_match_the_energyplus_dataset():
    path = _datasets_file()
    # skip where the EnergyPlus wheel lacks its DataSets; fail in CI
    require_file(path if path is not None else Path("DataSets/AirCooledChiller.idf"), "EnergyPlus data set")
    parsed = read_chiller_from_idf(path, TRANE_CGAM20.name)
    assert parsed == TRANE_CGAM20
    # another set parses too (catalogue numbers from the file's summary table)
    york = read_chiller_from_idf(path, "ElectricEIRChiller York YCAL0019EE 54.2kW/2.9COP")
    assert york.reference_capacity == 54160.0 and york.reference_cop == 2.9
    with pytest.raises(ValueError, match="no Chiller"):
        read_chiller_from_idf(path, "no such chiller")


def test_curves_are_normalised_at_reference_conditions():
    c = TRANE_CGAM20
    x, y = c.reference_leaving_chw, c.reference_entering_condenser
    assert c.capft(x, y) == pytest.approx(1.0, abs=0.02)
    assert c.eirft(x, y) == pytest.approx(1.0, abs=0.02)
    assert c.eirfplr(1.0) == pytest.approx(1.0, abs=0.02)
    ch = Chiller(CAP, TRANE_CGAM20, X_RANGE)
    cap = ch.available_capacity(x, y)
    assert cap == pytest.approx(CAP, rel=0.02)
    power, plr, frac = ch.power(cap, x, y)
    assert plr == pytest.approx(1.0) and frac == 1.0
    assert cap / power == pytest.approx(2.96, rel=0.02)


def test_hand_calculation_of_one_point():
    # SWT 8 °C, OAT 30 °C, load 20 kW, by hand from the file's coefficients.
    c = TRANE_CGAM20
    x, y = 8.0, 30.0
    capft = (
        1.0020652868
        + 0.0290829382 * x
        + 0.0004981323 * x * x
        + 0.0009088235 * y
        - 0.0001680612 * y * y
        - 0.0001752731 * x * y
    )
    eirft = (
        0.609429307
        - 0.0010745365 * x
        - 0.0000580474 * x * x
        - 0.0003768051 * y
        + 0.0004576827 * y * y
        - 0.0005942491 * x * y
    )
    plr = 20000.0 / (CAP * capft)
    eirfplr = 0.0546 + 0.7604 * plr + 0.1871 * plr * plr
    expected = CAP * capft / 2.96 * eirft * eirfplr
    power, p, _ = chiller_power(20000.0, x, y, CAP, 2.96, c)
    assert p == pytest.approx(plr, rel=1e-12)
    assert power == pytest.approx(expected, rel=1e-12)
    assert chiller_available_capacity(x, y, CAP, c) == pytest.approx(CAP * capft, rel=1e-12)


def test_cop_trends():
    ch = Chiller(CAP, TRANE_CGAM20, X_RANGE)
    cops = [
        ch.available_capacity(t, 30.0) / ch.power(ch.available_capacity(t, 30.0), t, 30.0)[0]
        for t in (4.0, 6.0, 10.0, 14.0, 15.0)
    ]
    assert all(b > a for a, b in zip(cops, cops[1:]))  # COP rises with SWT (extended range)
    by_oat = [
        ch.available_capacity(8.0, t) / ch.power(ch.available_capacity(8.0, t), 8.0, t)[0]
        for t in (20.0, 25.0, 30.0, 35.0, 40.0)
    ]
    assert all(b < a for a, b in zip(by_oat, by_oat[1:]))  # and falls with outdoor temperature
    # beyond the widened range the curve input is clamped (EnergyPlus behaviour)
    assert ch.available_capacity(18.0, 30.0) == ch.available_capacity(X_RANGE[1], 30.0)


def test_false_loading_and_cycling():
    ch = Chiller(CAP, TRANE_CGAM20, X_RANGE)
    cap = ch.available_capacity(7.0, 30.0)
    p_unload = ch.power(0.25 * cap, 7.0, 30.0)[0]
    # between min PLR 0.15 and min unloading 0.25: false loading, same power as at 0.25
    assert ch.power(0.2 * cap, 7.0, 30.0)[0] == pytest.approx(p_unload, rel=1e-12)
    # below min PLR: cycling, power proportional to the load
    p1 = ch.power(0.10 * cap, 7.0, 30.0)
    p2 = ch.power(0.05 * cap, 7.0, 30.0)
    assert p1[2] == pytest.approx(0.10 / 0.15) and p2[0] == pytest.approx(p1[0] / 2, rel=1e-12)
    assert p1[0] == pytest.approx(p_unload * 0.10 / 0.15, rel=1e-12)
    assert ch.power(0.0, 7.0, 30.0) == (0.0, 0.0, 0.0)
    # a load above capacity is capped at PLR_max
    assert ch.power(2 * cap, 7.0, 30.0)[1] == 1.0
    assert math.isfinite(ch.power(2 * cap, 7.0, 30.0)[0])


def test_clamped_vs_extrapolated_at_swt_12():
    """SWT 12 °C, 30 °C outdoor: extrapolated = the file's biquadratics evaluated at x = 12 (hand
    calculation CAPFT = 1.23570, EIRFT = 0.77486); clamped (EnergyPlus) = the values at the data
    limit x = 10 °C (CAPFT = 1.16614, EIRFT = 0.81521)."""
    from vavlab.hvac.chiller import CLAMPED, X_RANGE, Chiller

    ext = Chiller(38.8e3, TRANE_CGAM20, x_range=X_RANGE)
    clamp = Chiller(38.8e3, TRANE_CGAM20, x_range=CLAMPED)
    assert ext.available_capacity(12.0, 30.0) == pytest.approx(38.8e3 * 1.23570, rel=1e-5)
    assert clamp.available_capacity(12.0, 30.0) == pytest.approx(38.8e3 * 1.16614, rel=1e-5)
    assert clamp.available_capacity(12.0, 30.0) == clamp.available_capacity(10.0, 30.0)
    # full load: P = Q_avail / COP_ref · EIRFT · EIRFPLR(1) (EIRFPLR(1) = 1.0021)
    p_ext, _, _ = ext.power(38.8e3 * 1.23570, 12.0, 30.0)
    p_clamp, _, _ = clamp.power(38.8e3 * 1.16614, 12.0, 30.0)
    assert p_ext == pytest.approx(38.8e3 * 1.23570 / 2.96 * 0.77486 * 1.0021, rel=1e-4)
    assert p_clamp == pytest.approx(38.8e3 * 1.16614 / 2.96 * 0.81521 * 1.0021, rel=1e-4)
    # same 30 kW load: extrapolation credits SWT 12 °C with a higher COP than the data allow
    cop_ext = 30e3 / ext.power(30e3, 12.0, 30.0)[0]
    cop_clamp = 30e3 / clamp.power(30e3, 12.0, 30.0)[0]
    assert cop_ext > 1.02 * cop_clamp
    assert cop_clamp == pytest.approx(30e3 / clamp.power(30e3, 10.0, 30.0)[0], rel=1e-12)


def test_chiller_sizing_factor_and_plant_clamp_option():
    from vavlab.hvac.plant import Plant
    from vavlab.hvac.sizing import size_plant

    zones, area, vol = ("a", "b"), [100.0, 50.0], [300.0, 150.0]
    d1 = size_plant(zones, area, vol)
    d65 = size_plant(zones, area, vol, chiller_sizing_factor=0.65)
    assert d1.chiller_capacity == pytest.approx(d1.coil_design_duty)
    assert d65.chiller_capacity == pytest.approx(0.65 * d1.coil_design_duty)
    with pytest.raises(ValueError, match="chiller_sizing_factor"):
        size_plant(zones, area, vol, chiller_sizing_factor=0.0)
    # default: the Carrier 30RB100 set clamped to its data; its reference COP goes into the design
    assert d1.chiller_cop == CARRIER_30RB100.reference_cop == 2.8
    assert Plant(d1).summary()["chiller_chw_input_range_C"] == "4.44-15.56"
    assert Plant(d1).summary()["chiller_curve_set"] == CARRIER_30RB100.name
    dt = size_plant(zones, area, vol, chiller_curves=TRANE_CGAM20)
    assert dt.chiller_cop == 2.96
    trane = Plant(dt, chiller_curves=TRANE_CGAM20, chiller_clamp_to_data=False)
    assert trane.summary()["chiller_chw_input_range_C"] == "4-15"  # the old extrapolation, as before
    assert trane.chiller.data_limits == (5.56, 10.0, 4.44, 46.11)  # the data, not the widened range
    assert Plant(dt, chiller_curves=TRANE_CGAM20).summary()["chiller_chw_input_range_C"] == "5.56-10"


def test_default_curve_set_matches_the_dataset_and_covers_the_swt_range():
    path = _datasets_file()
    require_file(path if path is not None else Path("DataSets/AirCooledChiller.idf"), "EnergyPlus data set")
    assert read_chiller_from_idf(path, CARRIER_30RB100.name) == CARRIER_30RB100
    assert DEFAULT_CURVES is CARRIER_30RB100 and CURVE_SETS[DEFAULT_CHILLER] == CARRIER_30RB100.name
    # its data cover the SWT action range 4–15 °C but for 4.0–4.44 °C
    x_min, x_max, y_min, y_max = data_limits(CARRIER_30RB100)
    assert (x_min, x_max, y_min, y_max) == (4.44, 15.56, 29.44, 48.89)
    assert x_max >= X_RANGE[1] and x_min <= 4.44
    # every registered set is in the file, is air-cooled, and the embedded ones equal the file
    for short, full in CURVE_SETS.items():
        c = chiller_curve_set(short)
        assert c == read_chiller_from_idf(path, full), short
        assert c.reference_leaving_chw == 6.67 and c.reference_entering_condenser == 35.0
    assert chiller_curve_set(CARRIER_30RB100.name) is CARRIER_30RB100  # the object name works too
    assert chiller_curve_set("ElectricEIRChiller Trane CGAM30 99.2kW/2.96COP").reference_cop == 2.96


def test_unknown_curve_set_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown chiller 'carrier-30rb'.*carrier-30rb100.*trane-cgam20"):
        chiller_curve_set("carrier-30rb")
    with pytest.raises(ValueError, match="curve set name"):
        chiller_curve_set("")


def test_carrier_30rb100_at_ahri_rating_conditions():
    """Independent bars for the default set.

    AHRI 550/590 rating point of air-cooled chillers: 44 °F (6.67 °C) leaving water, 95 °F
    (35 °C) entering air; ASHRAE 90.1-2007 Table 6.8.1C requires of an air-cooled chiller with
    condenser (all capacities) a full-load COP >= 2.80 and an IPLV >= 3.05; the 30RB series is
    sold as 90.1-compliant and AHRI-certified (Carrier product data 30RB-13PD, the source the
    DataSet names). IPLV per AHRI 550/590: 0.01 A + 0.42 B + 0.45 C + 0.12 D with the COP at
    100/75/50/25 % load and 95/80/65/55 °F entering air. Tolerance: 1 % on the full-load COP
    (curve normalisation of the fit); the IPLV only as a lower bound, since the clamp at the data
    limit 29.44 °C (85 °F) credits no part-load gain below it (model COP 3.25 at 75/50/25 %).
    """
    ch = Chiller(100e3)
    cap = ch.available_capacity(6.67, 35.0) / CARRIER_30RB100.max_plr  # Q_ref · CAPFT
    assert cap == pytest.approx(100e3, rel=0.01)
    cops = []
    for load, ect_f in ((1.0, 95.0), (0.75, 80.0), (0.5, 65.0), (0.25, 55.0)):
        ect = (ect_f - 32.0) / 1.8
        q = load * 100e3
        cops.append(q / ch.power(q, 6.67, ect)[0])
    assert cops[0] == pytest.approx(2.80, rel=0.01)
    iplv = 0.01 * cops[0] + 0.42 * cops[1] + 0.45 * cops[2] + 0.12 * cops[3]
    assert iplv >= 3.05
    # the flat part-load curve: at 35 °C the EIR does not change between 30 % and 100 % load
    assert ch.power(30e3, 6.67, 35.0)[0] / 30e3 == pytest.approx(ch.power(90e3, 6.67, 35.0)[0] / 90e3, rel=1e-12)


def test_clamp_at_the_data_limits_of_the_default_set():
    """Clamped (default): outside [4.44, 15.56] °C leaving water and [29.44, 48.89] °C outdoor the
    curves are evaluated at the limit; extrapolated (option): the leaving-water range takes in
    4–15 °C (here 4.0–15.56, never narrower than the data), the outdoor range stays clamped."""
    clamp = Chiller(100e3)
    ext = Chiller(100e3, CARRIER_30RB100, X_RANGE)
    c = CARRIER_30RB100.capft.c
    by_hand = lambda x, y: c[0] + c[1] * x + c[2] * x * x + c[3] * y + c[4] * y * y + c[5] * x * y  # noqa: E731
    assert clamp.curves.capft(15.0, 35.0) == pytest.approx(by_hand(15.0, 35.0), rel=1e-12)  # inside: no clamp
    assert clamp.curves.capft(4.0, 35.0) == clamp.curves.capft(4.44, 35.0) == pytest.approx(by_hand(4.44, 35.0))
    assert clamp.curves.capft(17.0, 35.0) == clamp.curves.capft(15.56, 35.0)
    assert clamp.curves.eirft(8.0, 22.0) == clamp.curves.eirft(8.0, 29.44)  # mild weather: no further gain
    assert clamp.power(50e3, 8.0, 22.0) == clamp.power(50e3, 8.0, 29.44)
    assert ext.curves.capft(4.0, 35.0) == pytest.approx(by_hand(4.0, 35.0), rel=1e-12)  # extrapolated
    assert ext.curves.capft.x_max == 15.56 and ext.curves.eirft.y_min == 29.44
    assert ext.data_limits == clamp.data_limits == (4.44, 15.56, 29.44, 48.89)
