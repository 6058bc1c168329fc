"""Residual learning around Guideline 36 (the ``"g36"`` prior and action set) and its deployment.

An untrained residual model (zero mean head: residual 0) deploys as plain G36, so its closed loop
must equal ``simulate(Guideline36Controller())`` on 3 July to float noise; the action set travels
by name in the model's building record (the g36 set has 3 actions, like the paper's).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from rl_testutils import AREA, VOLUME, ZONES

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import SupervisoryActionSpace
from vavlab.errors import ConfigError, ModelCompatibilityError
from vavlab.hvac.sizing import size_plant
from vavlab.rl.config import TrainConfig
from vavlab.rl.policy import model_actions
from vavlab.rl.residual import ResidualSpec, residual_to_physical


def test_g36_prior_maps_residuals_to_scaled_offsets():
    design = size_plant(ZONES, AREA, VOLUME)
    space = SupervisoryActionSpace.for_design(design, actions="g36")
    spec = TrainConfig.from_preset("vavlab", actions="g36").residual_spec()
    assert spec is not None and spec.prior == "g36" and spec.scale == (2.0, 3.0, 1.0)
    vec = np.full(31, np.nan)  # the prior reads no observation entry
    np.testing.assert_array_equal(residual_to_physical(np.zeros(3), vec, 5, space, spec), [0.0, 0.0, 0.0])
    half = ResidualSpec(prior="g36", scale=(1.0, 1.5, 0.5))
    np.testing.assert_allclose(residual_to_physical(np.array([0.5, -1.0, 1.0]), vec, 5, space, half), [0.5, -1.5, 0.5])
    # residuals beyond ±1 are clipped first: 2 x 2 K would be 4 K
    np.testing.assert_allclose(residual_to_physical(np.array([2.0, 0.0, 0.0]), vec, 5, space, spec), [2.0, 0, 0])
    paper = SupervisoryActionSpace.for_design(design)
    with pytest.raises(ConfigError, match="needs the 'g36' action set"):
        residual_to_physical(np.zeros(3), vec, 5, paper, spec)
    with pytest.raises(ConfigError, match="residual_prior='g36'"):
        residual_to_physical(np.zeros(3), vec, 5, space, ResidualSpec())


def test_train_config_g36_actions():
    cfg = TrainConfig.from_preset("vavlab", actions="g36")
    assert cfg.residual and cfg.residual_prior == "g36" and cfg.comfort_weight == 100.0
    assert TrainConfig.from_preset("vavlab").residual_prior == "reference"  # unchanged default
    # the G36 prior reads no observation entry: the portable observation is allowed with it
    assert TrainConfig.from_preset("vavlab", actions="g36", observation="portable").residual
    with pytest.raises(ConfigError, match="Fix: residual_prior='g36'"):
        TrainConfig.from_preset("vavlab", actions="g36", residual_prior="reference")
    with pytest.raises(ConfigError, match="needs the 'g36' action set"):
        TrainConfig.from_preset("vavlab", residual_prior="g36")
    with pytest.raises(ConfigError, match="demonstrations 'reference'"):
        TrainConfig(actions="g36", demonstrations="reference")
    assert TrainConfig.from_dict(cfg.as_dict()).actions == "g36"


def test_model_actions_by_record_name_else_by_length():
    assert model_actions({"actions": "g36"}, 3) == "g36"
    assert model_actions({"zones": []}, 3) == "paper"  # a record of an earlier version
    assert model_actions(None, 4) == "extended"
    with pytest.raises(ModelCompatibilityError, match="'g36' action set"):
        model_actions({"actions": "g36"}, 4)
    with pytest.raises(ModelCompatibilityError, match="unknown action set"):
        model_actions({"actions": "five"}, 3)


def test_untrained_g36_residual_model_deploys_as_g36(tmp_path):
    from vavlab.env.building_record import read_model_record, write_model_record
    from vavlab.env.gym_env import AHUSupervisoryEnv
    from vavlab.env.run import simulate
    from vavlab.rl.policy import drl_controller
    from vavlab.rl.residual import ResidualAction
    from vavlab.rl.train import _make_model, model_record
    from vavlab.rl.wrappers import EpisodeLog
    from vavlab.spec import RunSpec

    run = RunSpec(start="07-03", end="07-03")
    config = TrainConfig.from_preset("vavlab", run=run, actions="g36")
    base = AHUSupervisoryEnv(run, observation=config.observation, actions="g36")
    try:
        spec = config.residual_spec()
        assert spec is not None
        model = _make_model(ResidualAction(EpisodeLog(base, 0), spec), config)
        path = tmp_path / "model.zip"
        model.save(path)
        write_model_record(path, model_record(base, config))  # the record train writes
    finally:
        base.close()
    assert read_model_record(path)["actions"] == "g36"
    ctrl = drl_controller(path)
    assert ctrl.actions_set == "g36" and isinstance(ctrl.base, Guideline36Controller)
    drl = simulate(ctrl, tmp_path / "drl", spec=run, plots=False)
    ref = simulate(Guideline36Controller(), tmp_path / "g36", spec=run, plots=False)
    for k in ("energy_fan_kWh", "energy_chiller_kWh", "energy_total_kWh", "zat_violation_degC"):
        assert drl.kpis[k] == pytest.approx(ref.kpis[k], rel=1e-12, abs=1e-12), k
    dec = pd.read_parquet(tmp_path / "drl" / "decisions.parquet")
    assert len(dec) == 26 and (dec[["sat_offset", "chw_offset", "zone_offset"]] == 0.0).all().all()
    # the same model with the record's set name removed reads as the paper's (by its 3 actions)
    record = dict(read_model_record(path) or {})
    record.pop("actions")
    record.pop("residual")
    other = tmp_path / "legacy.zip"
    model.save(other)
    write_model_record(other, record)
    legacy = drl_controller(other)
    assert legacy.actions_set == "paper" and isinstance(legacy.base, ASHRAE2006Controller)
