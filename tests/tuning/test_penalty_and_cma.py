"""The tuner's pieces without EnergyPlus: the comfort penalty by hand, the CMA-ES driver on known functions.

The driver (:func:`vavlab.tuning.cma_minimize`) is checked on a quadratic of known minimum in
the unit cube (the real objective is a month of closed loop: tests/tuning/test_tune_search.py
runs that on one day).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vavlab.control.search import SearchRuleSettings
from vavlab.errors import ConfigError
from vavlab.tuning import ComfortPenalty, SearchSettings, best_record, cma_minimize

TARGET = np.array([0.2, 0.8, 0.3, 0.6, 0.5, 0.4, 0.7, 0.1])


def kpis(zat=0.0, tdis=0.0, energy=1000.0):
    return {
        "energy_total_kWh": energy,
        "zat_violation_degC": zat,
        "tdis_Kh_per_zone": tdis,
        "ventilation_deficit_share": 0.0,
    }


def test_penalty_by_hand():
    p = ComfortPenalty()
    assert p(kpis(zat=0.5, tdis=0.1)) == 0.0  # on the limits: allowed
    assert p(kpis(zat=0.6)) == pytest.approx(1000.0 + 1e4 * 0.1)  # 2000 kWh
    assert p(kpis(tdis=0.12)) == pytest.approx(1000.0 + 1e5 * 0.02)  # 3000 kWh
    assert p(kpis(zat=1.0, tdis=0.2)) == pytest.approx(1000.0 + 5000.0 + 10000.0)
    assert p(kpis(zat=float("nan"))) == math.inf
    assert p.objective(kpis(zat=0.6, energy=1200.0)) == pytest.approx(3200.0)
    # steep: a breach by 0.001 °C·h ranks below a feasible run that uses 900 kWh more
    assert p.objective(kpis(zat=0.501, energy=1000.0)) > p.objective(kpis(zat=0.5, energy=1900.0))
    loose = ComfortPenalty(zat_limit=2.0, step_kWh=0.0, zat_slope=10.0)
    assert loose(kpis(zat=2.5)) == pytest.approx(5.0)


def sphere(calls):
    def evaluate(points, each):
        calls.extend(points)
        for j in reversed(range(len(points))):  # any order
            each(j, kpis(energy=100.0 * float(np.sum((points[j] - TARGET) ** 2))))

    return evaluate


def test_cma_finds_a_known_minimum_and_starts_at_the_start_point():
    calls: list = []
    hist = cma_minimize(sphere(calls), settings=SearchSettings(popsize=8, seed=1), generations=40)
    assert len(hist) == len(calls) == 320
    start = SearchSettings().start.to_unit()
    # the first member of generation 0 is the start point (the bound handling moves coordinates
    # on a bound slightly inside: valve at 1, economizer at 0)
    first = np.array([hist[0][f"x_{i}"] for i in range(8)])
    np.testing.assert_allclose(first[:6], start[:6], atol=1e-12)
    np.testing.assert_allclose(first[6:], start[6:], atol=0.05)
    f_start = 100.0 * np.sum((first - TARGET) ** 2)  # 50.4 kWh by hand of the quadratic
    best = best_record(hist)
    assert best["objective"] < 0.01 * f_start  # 40 generations in 8-D: within 1 % of the start's
    x = np.array([best[f"x_{i}"] for i in range(8)])
    np.testing.assert_allclose(x, TARGET, atol=0.03)
    assert all(0.0 <= r[f"x_{i}"] <= 1.0 for r in hist for i in range(8))
    # each record carries its parameters in physical units
    assert best["gain"] == pytest.approx(SearchRuleSettings.from_unit(x).gain)


def test_deterministic_and_resumes_mid_generation():
    settings = SearchSettings(popsize=4, seed=7)
    a = cma_minimize(sphere([]), settings=settings, generations=6)
    b = cma_minimize(sphere([]), settings=settings, generations=6)
    assert [r["objective"] for r in a] == [r["objective"] for r in b]
    other = cma_minimize(sphere([]), settings=SearchSettings(popsize=4, seed=8), generations=6)
    assert [r["objective"] for r in other] != [r["objective"] for r in a]
    # interrupted after 10 of 24 evaluations (inside generation 2), then continued
    calls: list = []
    new: list = []
    c = cma_minimize(sphere(calls), settings=settings, generations=6, history=a[:10], on_record=new.append)
    assert len(calls) == len(new) == 14
    assert [r["objective"] for r in c] == [r["objective"] for r in a]
    # a budget that grows continues the same search
    d = cma_minimize(sphere([]), settings=settings, generations=8, history=a)
    assert [r["objective"] for r in d[:24]] == [r["objective"] for r in a]


def test_numpy_global_generator_is_left_alone():
    np.random.seed(123)
    expected = np.random.rand(3)
    np.random.seed(123)
    cma_minimize(sphere([]), settings=SearchSettings(popsize=4), generations=2)
    np.testing.assert_array_equal(np.random.rand(3), expected)


def test_history_of_other_settings_is_refused():
    a = cma_minimize(sphere([]), settings=SearchSettings(popsize=4, seed=7), generations=2)
    with pytest.raises(ConfigError, match="another point at generation 0, member 1.*--no-resume"):
        cma_minimize(sphere([]), settings=SearchSettings(popsize=4, seed=9), generations=2, history=a)


def test_settings_errors():
    with pytest.raises(ConfigError, match="popsize must be an integer >= 2"):
        SearchSettings(popsize=1)
    with pytest.raises(ConfigError, match="sigma0 must be in"):
        SearchSettings(sigma0=0.0)
