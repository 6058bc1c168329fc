import math
import re

import numpy as np
import pytest

from vavlab.hvac.damper import Damper, damper_flow, damper_loss_coefficient, damper_position
from vavlab.hvac.valve import Valve, equal_percentage, installed_flow_fraction


def test_damper_characteristic_hand_values():
    # mid range: k = exp(a + b (1 − y)), a = −1.51, b = 9.45 -> k(0.5) = exp(3.215) = 24.903
    assert damper_loss_coefficient(0.5) == pytest.approx(math.exp(-1.51 + 9.45 * 0.5), rel=1e-12)
    assert damper_loss_coefficient(0.3) == pytest.approx(math.exp(-1.51 + 9.45 * 0.7), rel=1e-12)
    # ends: fully open k1 = 0.45, closed k0 = k1 / l² with leakage l = 1e-4
    assert damper_loss_coefficient(1.0) == pytest.approx(0.45)
    assert damper_loss_coefficient(0.0) == pytest.approx(0.45 / 1e-8, rel=1e-9)


def test_damper_monotone_continuous_and_invertible():
    y = np.linspace(0.0, 1.0, 2001)
    k = damper_loss_coefficient(y)
    assert np.all(np.diff(k) < 0)
    # continuity: the largest relative jump between neighbours is small (no steps at yL, yU)
    assert np.max(np.abs(np.diff(np.log(k)))) < 0.2
    assert np.allclose(damper_position(k), y, atol=1e-9)


def test_damper_flow_and_resistance():
    # fully open: passes v_open at dp_open; at 1/4 the pressure half the flow
    assert damper_flow(50.0, 1.0, 50.0, 0.4) == pytest.approx(0.4)
    assert damper_flow(12.5, 1.0, 50.0, 0.4) == pytest.approx(0.2)
    # closed: leakage 1e-4 of the open flow
    assert damper_flow(50.0, 0.0, 50.0, 0.4) == pytest.approx(0.4e-4, rel=1e-9)
    d = Damper(50.0, 0.4)
    for y in (0.05, 0.3, 0.6, 0.9):
        r = d.resistance(y)
        assert d.position_for_resistance(r) == pytest.approx(y, abs=1e-9)
        assert math.sqrt(50.0 / r) == pytest.approx(damper_flow(50.0, y, 50.0, 0.4), rel=1e-12)
    assert d.position_for_resistance(0.5 * d.r_open) == 1.0
    assert d.position_for_resistance(2 * d.r_closed) == 0.0


def test_valve_characteristic_hand_values():
    assert equal_percentage(1.0) == pytest.approx(1.0)
    assert equal_percentage(0.5) == pytest.approx(50**-0.5)  # 0.1414
    assert equal_percentage(0.0) == pytest.approx(1e-4)
    # authority 2/3 at phi = 0.141421: 0.141421 / sqrt(0.673333) = 0.141421 / 0.820569 = 0.172345
    assert installed_flow_fraction(50**-0.5, 2 / 3) == pytest.approx(0.172345, rel=1e-5)
    v = Valve()
    y = np.linspace(0, 1, 501)
    f = np.array([v.flow_fraction(x) for x in y])
    assert f[-1] == pytest.approx(1.0) and np.all(np.diff(f) > 0)
    assert np.allclose(f, installed_flow_fraction(equal_percentage(y), 2 / 3), rtol=1e-12)
    with pytest.raises(ValueError, match=re.escape("valve authority must be in (0, 1], got 0.0")):
        Valve(authority=0.0)
