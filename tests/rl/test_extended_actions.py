"""Training and deployment with the extended action set (issue 17): the zone offset is a
fourth action of the model, deployment reads the action count from the model."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vavlab.controllers import make_controller
from vavlab.env.run import simulate
from vavlab.errors import ConfigError
from vavlab.rl.config import TrainConfig
from vavlab.rl.train import train
from vavlab.spec import RunSpec


def test_train_config_actions_default_and_errors():
    assert TrainConfig().actions == "paper"
    assert TrainConfig.from_preset("vavlab").actions == "paper"
    # the default is left out of the recorded settings: checkpoints and study stages made before
    # the field existed keep their identity
    assert "actions" not in TrainConfig().as_dict()
    assert TrainConfig(actions="extended").as_dict()["actions"] == "extended"
    assert TrainConfig.from_dict(TrainConfig(actions="extended").as_dict()).actions == "extended"
    with pytest.raises(ConfigError, match="unknown action set 'four'"):
        TrainConfig(actions="four")


@pytest.mark.slow  # one short training run (two 1-day episodes) and a replay, ~40 s on 2 cores
def test_extended_model_trains_deploys_and_replays(tmp_path):
    run = RunSpec(start="07-03", end="07-03", seed=3)
    result = train(TrainConfig(episodes=2, run=run, actions="extended"), tmp_path / "train", progress=False)
    from stable_baselines3 import SAC

    model = SAC.load(result.model_path, device="cpu")
    assert model.action_space.shape == (4,)
    dec = pd.read_parquet(tmp_path / "train" / "deployment" / "decisions.parquet")
    assert {"swt", "damper", "valve", "zone_offset"} <= set(dec.columns)
    assert dec["zone_offset"].between(-1.0, 1.0).all()
    # deployment by name reads the action set from the model (4 actions) and replays the run
    ctrl = make_controller("drl", model=result.model_path)
    replay = simulate(ctrl, tmp_path / "replay", spec=run, plots=False)
    again = pd.read_parquet(tmp_path / "replay" / "decisions.parquet")
    np.testing.assert_allclose(again["zone_offset"], dec["zone_offset"], atol=1e-9)
    assert replay.kpis["energy_total_kWh"] == pytest.approx(result.deployment_kpis["energy_total_kWh"], rel=1e-9)
    ts = replay.timeseries
    applied = ts.loc[ts["operating"].astype(bool), "ctrl:applied_zone_offset"]
    assert applied.between(-1.0, 1.0).all() and applied.abs().max() > 0.0


@pytest.mark.slow  # one short training run (two 1-day episodes) and a replay, ~40 s on 2 cores
def test_g36_model_trains_deploys_and_replays(tmp_path):
    """The g36 action set (3 actions, like the paper's): the record names the set, the deployed
    model is the G36-based supervisor and replays the training run's deployment episode."""
    from vavlab.control.g36 import Guideline36Controller
    from vavlab.env.building_record import read_model_record

    run = RunSpec(start="07-03", end="07-03", seed=3)
    result = train(TrainConfig(episodes=2, run=run, actions="g36"), tmp_path / "train", progress=False)
    assert read_model_record(result.model_path)["actions"] == "g36"
    dec = pd.read_parquet(tmp_path / "train" / "deployment" / "decisions.parquet")
    assert {"sat_offset", "chw_offset", "zone_offset"} <= set(dec.columns) and "swt" not in dec.columns
    ctrl = make_controller("drl", model=result.model_path)
    assert isinstance(ctrl.base, Guideline36Controller)
    replay = simulate(ctrl, tmp_path / "replay", spec=run, plots=False)
    again = pd.read_parquet(tmp_path / "replay" / "decisions.parquet")
    for name in ("sat_offset", "chw_offset", "zone_offset"):
        np.testing.assert_allclose(again[name], dec[name], atol=1e-9)
    assert replay.kpis["energy_total_kWh"] == pytest.approx(result.deployment_kpis["energy_total_kWh"], rel=1e-9)
