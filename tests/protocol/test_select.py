"""Checkpoint selection on made-up validation KPIs, checked by hand."""

from __future__ import annotations

import math

import pytest

from vavlab.errors import ConfigError
from vavlab.kpi.comfort import ComfortBounds
from vavlab.protocol.select import checkpoints_to_validate, select_checkpoint


def cand(ep: int, energy: float, zat: float, tdis: float) -> dict:
    return {"checkpoint": ep, "energy_total_kWh": energy, "zat_violation_degC": zat, "tdis_Kh_per_zone": tdis}


VALIDATION = [
    cand(1, 1500.0, 0.00, 0.000),  # feasible, expensive
    cand(2, 1200.0, 3.20, 0.400),  # cheapest of all, but far outside the comfort bounds
    cand(3, 1350.0, 0.40, 0.050),  # feasible and the cheapest feasible one -> selected
    cand(4, 1340.0, 0.60, 0.020),  # cheaper, but ZAT violation 0.6 > 0.5
    cand(5, 1345.0, 0.10, 0.120),  # cheaper, but tdis 0.12 > 0.1
    cand(6, float("nan"), float("nan"), float("nan")),  # its validation run failed
]


def test_selects_the_cheapest_checkpoint_within_the_comfort_bounds():
    s = select_checkpoint(VALIDATION)
    assert s["checkpoint"] == 3 and s["feasible"] is True
    assert (s["n_candidates"], s["n_feasible"]) == (5, 2)
    assert s["energy_total_kWh"] == 1350.0


def test_bounds_are_inclusive_and_configurable():
    assert select_checkpoint([cand(1, 1400.0, 0.5, 0.1), cand(2, 1300.0, 0.51, 0.1)])["checkpoint"] == 1
    loose = ComfortBounds(zat_max=1.0, tdis_max=0.2)
    assert select_checkpoint(VALIDATION, comfort=loose)["checkpoint"] == 4  # 1340 kWh, 0.6 °C·h


def test_without_a_feasible_checkpoint_the_least_violating_one():
    s = select_checkpoint(
        [
            cand(1, 1000.0, 5.0, 0.1),  # excess max(5/0.5, 0.1/0.1) = 10
            cand(2, 1100.0, 1.0, 0.3),  # excess max(2, 3) = 3 -> selected
            cand(3, 1050.0, 2.0, 0.1),  # excess 4
        ]
    )
    assert s["checkpoint"] == 2 and s["feasible"] is False and s["n_feasible"] == 0


def test_ties_go_to_the_earlier_checkpoint():
    assert select_checkpoint([cand(7, 1300.0, 0.0, 0.0), cand(3, 1300.0, 0.1, 0.0)])["checkpoint"] == 3


def test_no_validation_results_is_an_error():
    with pytest.raises(ValueError, match="all validation runs failed"):
        select_checkpoint([cand(1, math.nan, math.nan, math.nan), {"checkpoint": 2}])


def test_every_kth_checkpoint_keeps_the_last():
    eps = range(1, 20)  # 20 episodes: checkpoints 1..19
    assert checkpoints_to_validate(eps) == list(range(1, 20))
    assert checkpoints_to_validate(eps, every=5) == [4, 9, 14, 19]
    assert checkpoints_to_validate([1], every=3) == [1]
    # checkpoint 0 (before any online episode: a residual policy's prior) is always a candidate
    assert checkpoints_to_validate(range(0, 10), every=3) == [0, 3, 6, 9]
    assert checkpoints_to_validate(range(0, 6), every=2) == [0, 1, 3, 5]
    with pytest.raises(ValueError, match="select_every"):
        checkpoints_to_validate(eps, every=0)


def test_selection_by_cost_picks_another_checkpoint_than_by_energy():
    # checkpoint 2 uses the least energy, checkpoint 3 shifts its load to cheaper hours and
    # costs less; 4 is the cheapest of all but breaks the tdis bound; 5 has no cost KPI
    table = [
        {**cand(1, 1300.0, 0.10, 0.02), "cost_total": 130.0},
        {**cand(2, 1250.0, 0.20, 0.03), "cost_total": 128.0},
        {**cand(3, 1280.0, 0.30, 0.04), "cost_total": 121.5},
        {**cand(4, 1260.0, 0.10, 0.30), "cost_total": 110.0},
        cand(5, 1200.0, 0.00, 0.00),
    ]
    by_energy = select_checkpoint(table)
    by_cost = select_checkpoint(table, objective="cost")
    assert by_energy["checkpoint"] == 5 and "cost_total" not in by_energy
    assert by_cost["checkpoint"] == 3 and by_cost["feasible"] is True
    assert by_cost["cost_total"] == 121.5 and by_cost["energy_total_kWh"] == 1280.0
    assert by_cost["objective"] == "cost" and (by_cost["n_candidates"], by_cost["n_feasible"]) == (4, 3)
    # without checkpoint 5 (no cost KPI) the energy choice is 2: still not the cost choice
    assert select_checkpoint(table[:4])["checkpoint"] == 2
    with pytest.raises(ConfigError, match="objective 'price' is not one of energy, cost.*Fix"):
        select_checkpoint(table, objective="price")
