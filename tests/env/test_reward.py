import pytest

from vavlab.env.reward import reward, sat_violation_term, zat_violation_term


def test_zat_term_hand_values():
    # setpoint 24: 22.5 is 1.5 below (linear: 1.5), 25.5 is 1.5 above (square: 2.25), 24.9 inside
    assert zat_violation_term([[22.5, 25.5, 24.9]]) == pytest.approx(1.5 + 2.25)
    # exactly at the band edge: no penalty (strict inequalities of Eq. 2)
    assert zat_violation_term([23.0, 25.0]) == 0.0
    # summed over samples and zones
    assert zat_violation_term([[26.0, 22.0], [26.0, 24.0]]) == pytest.approx(4 + 2 + 4)


def test_sat_term_hand_values():
    assert sat_violation_term([11.0, 12.0, 15.0, 18.0, 19.5]) == pytest.approx(1.0 + 2.25)


def test_reward_is_negative_sum():
    assert reward(0.2, 1.3, 2.25, 1.0) == pytest.approx(-4.75)
