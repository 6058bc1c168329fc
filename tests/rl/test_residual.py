"""Residual actions around the reference prior (issue 14, the ``vavlab`` recipe).

The prior on the observation vector is checked by hand against the reference rule's
definition (``vavlab.control.reference``), the residual map by hand, and in closed loop: a
residual SAC model that has not learned (zero mean head) deployed through ``drl_controller``
must give the ``reference`` controller's energy (the independent, stateful implementation of
the same rule) on 3–4 July, within 0.5 %.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from rl_testutils import AREA, VOLUME, ZONES

from vavlab.control.hybrid import SupervisoryActionSpace
from vavlab.errors import ConfigError
from vavlab.hvac.sizing import size_plant
from vavlab.rl.config import TrainConfig
from vavlab.rl.residual import (
    PriorSettings,
    ResidualSpec,
    held_noise_policy,
    observation_indices,
    reference_prior,
    residual_to_physical,
)

N = 5


@pytest.fixture(scope="module")
def space():
    return SupervisoryActionSpace.for_design(size_plant(ZONES, AREA, VOLUME))


def vector(*, sat=15.0, swt=8.0, hour=10.0, zat=24.0, variant_extra=3):
    """An observation vector with the entries the prior reads set (the rest arbitrary)."""
    v = np.full(15 + 2 * N + variant_extra, 0.5)
    ix = observation_indices(N)
    v[ix["sat"]], v[ix["swt"]], v[ix["hour"]] = sat, swt, hour
    v[ix["zat"]] = zat
    return v


def test_observation_indices_follow_table_3():
    from vavlab.env.observation import observation_names

    names = observation_names(size_plant(ZONES, AREA, VOLUME), "vavlab")
    ix = observation_indices(N)
    assert names[ix["sat"]] == "sat [°C]" and names[ix["swt"]] == "swt [°C]" and names[ix["hour"]] == "hour [h]"
    assert [n.split(":")[0] for n in names[ix["zat"]]] == ["zat"] * N


def test_prior_by_hand(space):
    s = PriorSettings()
    # 10:00, SAT 15 °C, zones at 24 °C: target 14.5 °C, SWT 8 − 1.0·(15 − 14.5) = 7.5 °C
    np.testing.assert_allclose(reference_prior(vector(), N, space), [7.5, space.min_oa_damper, 1.0])
    # one zone at 23.0 °C (< 23.3): target 16.5 °C, SWT 8 − (15 − 16.5) = 9.5 °C
    zat = np.array([24.0, 23.0, 24.0, 24.0, 24.0])
    assert reference_prior(vector(zat=zat), N, space)[0] == pytest.approx(9.5)
    # 07:00 (before 08:00): target 17 °C: 8 − (15 − 17) = 10 °C
    assert reference_prior(vector(hour=7.0), N, space)[0] == pytest.approx(10.0)
    # first decision of the day (06:00, the HVAC start): SWT 12 °C whatever the SAT
    assert reference_prior(vector(hour=6.0, sat=25.0), N, space)[0] == s.first_swt
    # clipped to the action bounds: 5 − (25 − 14.5) = −5.5 → 4 °C
    assert reference_prior(vector(swt=5.0, sat=25.0), N, space)[0] == pytest.approx(space.swt_low)
    # economizer (search prior): outdoor 15 °C below the 18 °C limit and the zones: damper open
    vec = vector()
    vec[observation_indices(N)["outdoor"]] = 15.0
    assert reference_prior(vec, N, space, PriorSettings(economizer_limit=18.0))[1] == 1.0
    assert reference_prior(vec, N, space, PriorSettings(economizer_limit=14.0))[1] == space.min_oa_damper
    assert reference_prior(vec, N, space)[1] == space.min_oa_damper  # reference: no economizer
    # the paper variant (no calendar features) reads the same entries
    assert reference_prior(vector(variant_extra=0), N, space)[0] == pytest.approx(7.5)


def test_residual_map_by_hand(space):
    spec = ResidualSpec()  # ±3 K, ±0.5, ±0.5
    vec = vector()  # prior (7.5, y_min, 1.0)
    np.testing.assert_allclose(residual_to_physical(np.zeros(3), vec, N, space, spec), [7.5, space.min_oa_damper, 1.0])
    np.testing.assert_allclose(
        residual_to_physical(np.array([1.0, 1.0, -1.0]), vec, N, space, spec),
        [10.5, space.min_oa_damper + 0.5, 0.5],
    )
    # below the bounds: damper at its floor, SWT 7.5 − 3·(2/3) = 5.5; a residual beyond ±1 is clipped first
    np.testing.assert_allclose(
        residual_to_physical(np.array([-2 / 3, -1.0, 5.0]), vec, N, space, spec), [5.5, space.min_oa_damper, 1.0]
    )
    with pytest.raises(ValueError, match="3 values"):
        residual_to_physical(np.zeros(4), vec, N, space, spec)


def test_spec_round_trip_and_errors():
    spec = ResidualSpec(scale=(2.0, 0.3, 0.4), settings=PriorSettings(target_day=15.0, economizer_limit=18.0))
    assert ResidualSpec.from_dict(json.loads(json.dumps(spec.as_dict()))) == spec
    with pytest.raises(ConfigError, match="unknown residual prior 'a2006'"):  # ('g36' is a prior now)
        ResidualSpec(prior="a2006")
    with pytest.raises(ConfigError, match="residual scale must be 3 or 4 values >= 0, at least one > 0"):
        ResidualSpec(scale=(0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match="residual scale must be 3 or 4 values >= 0"):
        ResidualSpec(scale=(1.0, -0.1, 1.0))
    assert ResidualSpec(scale=(1.0, 0.0, 1.0)).scale == (1.0, 0.0, 1.0)  # 0: that action is the prior's
    with pytest.raises(ConfigError, match="demonstration_noise"):
        TrainConfig(demonstration_noise=(1.5,))


def test_held_noise_changes_every_hold_decisions():
    policy = held_noise_policy(0.3, seed=1, hold=4)
    a = np.array([policy(np.zeros(3)) for _ in range(12)])
    assert (a[0] == a[3]).all() and not (a[3] == a[4]).all() and (a[4] == a[7]).all()
    assert np.abs(a).max() <= 1.0
    b = np.array([held_noise_policy(0.3, seed=1, hold=4)(np.zeros(3)) for _ in range(1)])
    np.testing.assert_array_equal(a[:1], b)  # same seed, same draws


@pytest.mark.parametrize(
    ("actions", "reference", "rel"),
    [("paper", "reference", 5e-3), ("extended", "reference+0.7K", 1e-2)],
)
def test_untrained_residual_model_deploys_as_the_reference_rule(tmp_path, actions, reference, rel):
    """Zero mean head → residual 0 → the prior: the same closed loop as the ``reference`` controller
    (extended actions: the prior's 0.7 K zone offset, i.e. ``reference+0.7K``, whose A2006 base
    has the 24.7 °C setpoint, an independent path from the hybrid's per-decision offset)."""
    from vavlab.controllers import make_controller
    from vavlab.env.building_record import building_record, write_model_record
    from vavlab.env.gym_env import AHUSupervisoryEnv
    from vavlab.env.run import simulate
    from vavlab.rl.policy import drl_controller
    from vavlab.rl.residual import ResidualAction
    from vavlab.rl.train import _make_model
    from vavlab.rl.wrappers import EpisodeLog
    from vavlab.spec import RunSpec

    run = RunSpec(start="07-03", end="07-04")
    config = TrainConfig.from_preset("vavlab", run=run, actions=actions)
    assert config.residual
    base = AHUSupervisoryEnv(run, observation=config.observation, actions=actions)
    try:
        env = ResidualAction(EpisodeLog(base, 0), config.residual_spec())
        model = _make_model(env, config)
        path = tmp_path / "model.zip"
        model.save(path)
        spec = config.residual_spec()
        assert spec is not None
        write_model_record(path, building_record(base.design, observation="vavlab", residual=spec.as_dict()))
    finally:
        base.close()
    drl = simulate(drl_controller(path), tmp_path / "drl", spec=run, plots=False)
    ref = simulate(make_controller(reference), tmp_path / "ref", spec=run, plots=False)
    # measured: paper 94.51 kWh both (the prior reads the measured SWT, the rule its own
    # setpoint); extended, 0.5 K prior: 84.74 (residual) vs 85.26 kWh (reference+0.5K): the hybrid
    # moves the setpoint from the day's first decision, the base from the start of occupancy
    # (0.6 %); 0.7 K prior (the default): 81.37 vs 81.98 kWh (reference+0.7K, 0.75 %). The
    # fault of a prior at 0 K deploys to the 0 K rule's 94.5 kWh (+11 %): fails.
    assert drl.kpis["energy_total_kWh"] == pytest.approx(ref.kpis["energy_total_kWh"], rel=rel)
    assert drl.kpis["zat_violation_degC"] <= 0.1


def test_residual_map_with_the_zone_offset(space):
    """Extended actions: the offset's prior is 0.7 K, its residual ±0.3 K, within its -1..+1 K bounds."""
    ext = SupervisoryActionSpace(min_oa_damper=space.min_oa_damper, actions="extended")
    cfg = TrainConfig.from_preset("vavlab", actions="extended", residual_scale=(3.0, 0.5, 0.5))
    spec = cfg.residual_spec()
    assert spec is not None and spec.scale == (3.0, 0.5, 0.5, 0.3)
    vec = vector()  # prior (7.5, y_min, 1.0, 0.7)
    np.testing.assert_allclose(
        residual_to_physical(np.zeros(4), vec, N, ext, spec), [7.5, space.min_oa_damper, 1.0, 0.7]
    )
    np.testing.assert_allclose(residual_to_physical(np.array([0.0, 0.0, 0.0, 0.5]), vec, N, ext, spec)[3], 0.85)
    np.testing.assert_allclose(residual_to_physical(np.array([0.0, 0.0, 0.0, -1.0]), vec, N, ext, spec)[3], 0.4)
    np.testing.assert_allclose(residual_to_physical(np.array([0.0, 0.0, 0.0, 1.0]), vec, N, ext, spec)[3], 1.0)
    # another prior offset and scale: 0.2 K ± 0.3 K (the symmetric bounds let it pre-cool to -0.1 K)
    other = TrainConfig.from_preset("vavlab", actions="extended", prior_zone_offset=0.2, zone_offset_scale=0.3)
    spec2 = other.residual_spec()
    assert spec2 is not None
    np.testing.assert_allclose(
        residual_to_physical(np.array([0.0, 0.0, 0.0, -1.0]), vec, N, ext, spec2)[3], -0.1, atol=1e-12
    )
    # a prior at the lower bound is clipped there: -0.9 K - 0.3 K -> -1 K
    low = TrainConfig.from_preset("vavlab", actions="extended", prior_zone_offset=-0.9, zone_offset_scale=0.3)
    spec3 = low.residual_spec()
    assert spec3 is not None
    np.testing.assert_allclose(residual_to_physical(np.array([0.0, 0.0, 0.0, -1.0]), vec, N, ext, spec3)[3], -1.0)
    np.testing.assert_allclose(residual_to_physical(np.array([0.0, 0.0, 0.0, 0.5]), vec, N, ext, spec2)[3], 0.35)
    # a record made before the prior offset existed (no zone_offset in its settings) reads as 0 K
    old = ResidualSpec.from_dict({"prior": "reference", "scale": [3.0, 0.5, 0.5, 1.0], "settings": {}})
    assert residual_to_physical(np.zeros(4), vec, N, ext, old)[3] == 0.0
    with pytest.raises(ConfigError, match="prior_zone_offset"):
        TrainConfig.from_preset("vavlab", actions="extended", prior_zone_offset=1.5)


def test_extended_recipe_defaults_comfort_weight_by_action_set():
    """The KPI reward's comfort weight and the residual scales follow the action set unless
    given: 10 kWh per K·h and (3 K, 0.5, 0.5) with the paper actions (the vavlab rows keep their
    identity), 100 and the zone offset alone with the extended actions; the learning reward
    uses the weight (by hand for one step)."""
    from vavlab.rl.wrappers import learning_reward

    paper = TrainConfig.from_preset("vavlab")
    ext = TrainConfig.from_preset("vavlab", actions="extended")
    assert paper.comfort_weight == 10.0 and ext.comfort_weight == 100.0
    assert paper.residual_scale == (3.0, 0.5, 0.5) and ext.residual_scale == (0.0, 0.0, 0.0)
    assert paper.as_dict()["residual_scale"] == [3.0, 0.5, 0.5]  # paper-action identity kept
    spec = ext.residual_spec()
    assert spec is not None and spec.scale == (0.0, 0.0, 0.0, 0.3)  # the offset alone is learned
    assert paper.as_dict()["comfort_weight"] == 10.0 and "prior_zone_offset" not in paper.as_dict()
    assert ext.as_dict()["prior_zone_offset"] == 0.7 and ext.as_dict()["zone_offset_scale"] == 0.3
    assert TrainConfig.from_preset("vavlab", actions="extended", comfort_weight=10.0).comfort_weight == 10.0
    step = {"energy_fan_kWh": 0.25, "energy_chiller_kWh": 1.5, "comfort_Kh": 0.02, "reward": -3.0}
    assert learning_reward(step, ext) == pytest.approx(-(0.25 + 1.5) - 100.0 * 0.02)
    assert learning_reward(step, paper) == pytest.approx(-(0.25 + 1.5) - 10.0 * 0.02)
    with pytest.raises(ConfigError, match="comfort_weight"):
        TrainConfig.from_preset("vavlab", actions="extended", comfort_weight=-1.0)


def test_zero_residual_scale_holds_the_action_at_the_prior(space):
    """A 0 scale: that action is the prior's exactly, whatever the agent outputs (the offset-only
    recipe learns the zone offset alone), and the offset moves by 0.3 K per unit around 0.7 K."""
    ext = SupervisoryActionSpace(min_oa_damper=space.min_oa_damper, actions="extended")
    cfg = TrainConfig.from_preset("vavlab", actions="extended")  # the default: (0, 0, 0)
    spec = cfg.residual_spec()
    assert spec is not None and spec.scale == (0.0, 0.0, 0.0, 0.3)
    vec = vector()
    prior = residual_to_physical(np.zeros(4), vec, N, ext, spec)
    rng = np.random.default_rng(0)
    for a in rng.uniform(-1.0, 1.0, size=(20, 4)):
        out = residual_to_physical(a, vec, N, ext, spec)
        np.testing.assert_array_equal(out[:3], prior[:3])
        assert out[3] == pytest.approx(0.7 + 0.3 * a[3], abs=1e-12)
    with pytest.raises(ConfigError, match="no action to learn"):
        TrainConfig.from_preset("vavlab", residual_scale=(0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match="residual_scale"):
        TrainConfig.from_preset("vavlab", residual_scale=(-1.0, 0.5, 0.5))
