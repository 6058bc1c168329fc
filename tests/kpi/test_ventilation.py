"""The ASHRAE 62.1 multiple-zone requirement (vavlab.kpi.ventilation) by hand."""

from __future__ import annotations

import numpy as np
import pytest

from vavlab.kpi.ventilation import (
    anticipated_oa_requirement,
    breathing_zone_oa,
    oa_requirement,
    system_oa_requirement,
    zone_effectiveness,
)


def test_system_requirement_by_hand():
    # V_bz 0.04 / 0.02, E_z 1: Z_pz 0.1 / 0.2; V_ps 0.5, X_s 0.1, E_v 0.9, V_ot 0.05/0.9
    assert system_oa_requirement([0.04, 0.02], [1.0, 1.0], [0.4, 0.1], 0.05, 0.1) == pytest.approx(0.05 / 0.9)
    # E_z 0.8 in zone B: Z_B 0.25, E_v 0.85
    assert system_oa_requirement([0.04, 0.02], [1.0, 0.8], [0.4, 0.1], 0.05, 0.1) == pytest.approx(0.05 / 0.85)
    # the cap: V_pz B 0.025 -> Z_B 0.8, X_s 0.05/0.425, E_v 0.3176, V_ou/E_v 0.157 > 0.1
    assert system_oa_requirement([0.04, 0.02], [1.0, 1.0], [0.4, 0.025], 0.05, 0.1) == 0.1
    # no primary flow in a zone, or E_v <= 0: the design intake
    assert system_oa_requirement([0.04, 0.02], [1.0, 1.0], [0.4, 0.0], 0.05, 0.1) == 0.1
    assert system_oa_requirement([0.04, 0.02], [1.0, 1.0], [0.4, 0.01], 0.05, 0.1) == 0.1


def test_breathing_zone_and_effectiveness():
    # 62.1 Table 6.2.2.1 office: 2.5 L/s·person x 5/100 m² + 0.3 L/s·m² = 0.425 L/s·m²
    np.testing.assert_allclose(breathing_zone_oa([100.0, 20.0]), [0.0425, 0.0085], rtol=1e-12)
    np.testing.assert_array_equal(zone_effectiveness(13.0, np.array([24.0, 12.0])), [1.0, 0.8])


def test_small_office_design_is_the_design_intake():
    """At the design zone flows the formula gives no more than the sized V_ot (0.264 m³/s)."""
    from vavlab.hvac.sizing import size_plant

    d = size_plant(["a", "b"], [100.0, 60.0], [300.0, 180.0])
    v_bz = breathing_zone_oa(d.floor_area)
    v = system_oa_requirement(
        list(v_bz), [0.8, 0.8], list(d.zone_design_mass_flow / 1.2), d.oa_uncorrected, d.oa_design_total
    )
    z = (v_bz / 0.8) / (d.zone_design_mass_flow / 1.2)
    e_v = 1.0 + d.oa_uncorrected / float((d.zone_design_mass_flow / 1.2).sum()) - z.max()
    assert v == pytest.approx(min(d.oa_uncorrected / e_v, d.oa_design_total), rel=1e-12)


def test_vectorised_equals_scalar_and_anticipation():
    rng = np.random.default_rng(3)
    v_bz = np.array([0.04, 0.02, 0.03])
    v_pz = rng.uniform(0.0, 0.5, size=(200, 3))
    v_pz[::17, 1] = 0.0
    e_z = np.where(rng.uniform(size=(200, 3)) < 0.5, 1.0, 0.8)
    got = oa_requirement(v_bz, e_z, v_pz, 0.06, 0.12)
    ref = [system_oa_requirement(list(v_bz), list(e), list(v), 0.06, 0.12) for e, v in zip(e_z, v_pz)]
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    a = anticipated_oa_requirement([0.04, 0.02], [1.0, 1.0], [0.4, 0.1], [0.2, 0.05], 0.05, 0.1)
    assert a == pytest.approx(0.0625)  # the commanded (falling) flows ask for more
