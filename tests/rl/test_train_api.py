"""vavlab.train: the defaults of `vavlab train`, settings checked before anything is written,
and (slow) the same model as the command."""

from __future__ import annotations

import inspect

import pytest

import vavlab
from vavlab.cli import build_parser, main
from vavlab.errors import ConfigError, InputTypeError
from vavlab.rl.config import TrainConfig
from vavlab.rl.presets import PRESETS
from vavlab.spec import RunSpec


def test_the_defaults_are_those_of_vavlab_train():
    cli = build_parser().parse_args(["train", "--out", "x"])
    params = inspect.signature(vavlab.train).parameters
    assert params["preset"].default == cli.preset == "vavlab"
    assert params["resume"].default is cli.resume is True
    # the Python default preset is the command's too
    assert inspect.signature(TrainConfig.from_preset).parameters["name"].default == "vavlab"
    assert TrainConfig.from_preset() == TrainConfig(**PRESETS["vavlab"].settings, preset="vavlab")
    assert TrainConfig.from_preset().episodes == 4 and TrainConfig().episodes == 20  # TrainConfig(): the paper's


def test_bad_settings_are_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "train"
    with pytest.raises(ConfigError, match=r"unknown training setting\(s\) \['episode'\]"):
        vavlab.train(out_dir=out, episode=3)
    with pytest.raises(ConfigError, match="were given with a whole config"):
        vavlab.train(TrainConfig(), out_dir=out, episodes=3)
    with pytest.raises(InputTypeError, match="config must be a vavlab.rl.config.TrainConfig"):
        vavlab.train("paper", out_dir=out)
    with pytest.raises(ConfigError, match="unknown training preset 'fast'"):
        vavlab.train(out_dir=out, preset="fast")
    with pytest.raises(ConfigError, match="episodes must be >= 2"):
        vavlab.train(out_dir=out, episodes=1)
    assert not out.exists()


@pytest.mark.slow  # two 1-day trainings of 2 episodes with their deployments: ~40 s
def test_the_same_model_as_the_command(tmp_path):
    import hashlib

    import pandas as pd
    from stable_baselines3 import SAC

    def digest(path) -> str:
        h = hashlib.sha256()
        for key, value in sorted(SAC.load(path, device="cpu").policy.state_dict().items()):
            h.update(key.encode())
            h.update(value.cpu().numpy().tobytes())
        return h.hexdigest()

    result = vavlab.train(out_dir=tmp_path / "py", episodes=2, run=RunSpec(start="07-03", end="07-03", seed=5))
    args = ["train", "--episodes", "2", "--start", "07-03", "--end", "07-03", "--seed", "5", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "cli")]) == 0
    assert digest(result.model_path) == digest(tmp_path / "cli" / "model.zip")
    cli = pd.read_csv(tmp_path / "cli" / "episodes.csv")
    assert result.episodes["kind"].tolist() == cli["kind"].tolist() == ["expert_prior", "train", "deployment"]
    assert (result.episodes["energy_total_kWh"].to_numpy() == cli["energy_total_kWh"].to_numpy()).all()


def test_search_params_make_the_search_rule_the_prior_as_on_the_command_line(tmp_path):
    from vavlab.api import _preset_config

    search = tmp_path / "search.json"
    config = _preset_config("vavlab", {"search_params": str(search)})
    assert (config.residual_prior, config.search_params) == ("search", str(search))
    assert _preset_config("vavlab", {"search_params": str(search), "residual_prior": "reference"}).residual_prior == (
        "reference"
    )
