"""G36Zone.step (the controller's per-step zone path) against cooling_loop + airflow_setpoint.

``step`` writes the Hysteresis, TrueDelay, GreaterThreshold and TrueHold updates out on the
blocks' state; the blocks' ``update`` methods (tested against the CDL semantics in
test_blocks.py) and the two methods that call them are the reference. Over long random
sequences that cross every threshold and hold time (zone temperature around the setpoint, SAT
around the zone, all modes, the requests sampled in between) the outputs and every block's
state must stay equal at every step.
"""

from __future__ import annotations

import math

import numpy as np

from vavlab.control.g36_zone import G36Zone


def _flat(v):
    """A block's state as nested tuples (slotted sub-blocks expanded, NaN comparable)."""
    # __slots__ when interpreted, __mypyc_attrs__ when the block class is compiled (mypyc)
    names = getattr(type(v), "__slots__", None) or getattr(type(v), "__mypyc_attrs__", None)
    if names is not None:
        return tuple(_flat(getattr(v, k)) for k in names)
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return v


def _state(z: G36Zone) -> tuple:
    blocks = (z._pi,) + z._blocks
    return (
        z._active,
        z.u_cool,
        z.v_set,
        z.sat_requests,
        z.pressure_requests,
        tuple(_flat(b) for b in blocks),
    )


def test_step_equals_cooling_loop_then_airflow_setpoint():
    rng = np.random.default_rng(36)
    fused = G36Zone(0.3845, 0.08, 0.01, 0.02)
    ref = G36Zone(0.3845, 0.08, 0.01, 0.02)
    seen = {"enabled": 0, "disabled again": 0, "cooling held": 0, "sat high": 0, "v between": 0}
    t_zone = 24.0
    was_active = False
    for k in range(6000):
        mode = int(rng.choice([1, 1, 1, 2, 3, 7]))
        t_zone += rng.normal(0.0, 0.15) - 0.02 * (t_zone - 24.2)
        t_set = 24.0 if rng.uniform() > 0.01 else 26.7
        t_sup = t_zone + rng.normal(-0.5, 0.6)
        dt = 60.0 if rng.uniform() > 0.05 else 30.0
        u, v = fused.step(mode, t_zone, t_set, t_sup, dt)
        u_ref = ref.cooling_loop(t_zone, t_set, dt)
        v_ref = ref.airflow_setpoint(mode, t_sup, t_zone, dt)
        assert (u, v) == (u_ref, v_ref), k
        if k % 2 == 0:  # the requests read the same state
            damper = rng.uniform(0.8, 1.0)
            for z in (fused, ref):
                z.suppression(t_set, t_zone, 120.0)
                z.requests(t_zone, t_set, u, v, 0.8 * v, damper, 120.0)
        assert _state(fused) == _state(ref), k
        seen["enabled"] += fused._active and not was_active
        seen["disabled again"] += was_active and not fused._active
        seen["cooling held"] += fused._coo_hold.y and not fused._coo_gt.y
        seen["sat high"] += fused._sat_gt.y
        seen["v between"] += fused.v_min < v < fused.v_cool_max
        was_active = fused._active
    assert all(seen.values()), seen
