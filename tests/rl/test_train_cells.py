"""Training over cells: episodes drawn from the train cells, of different lengths, each row its cell's."""

from __future__ import annotations

import pandas as pd
import pytest

from vavlab.errors import ConfigError
from vavlab.rl.config import TrainConfig
from vavlab.rl.train import train
from vavlab.spec import RunSpec

# two cells of one and two weekdays: a learner that assumed the warm-start episode's length fails
CELLS = """
[variants]
rotated = { north_axis = 90.0 }

[[train]]
name = "one-day"
weather = "chicago"
building = "small-office"
period = "07-03..07-03"

[[train]]
name = "two-days"
weather = "chicago"
building = "rotated"
period = "07-05..07-06"
"""


def test_training_over_cells_of_different_lengths(tmp_path):
    path = tmp_path / "cells.toml"
    path.write_text(CELLS, encoding="utf-8")
    config = TrainConfig(episodes=5, run=RunSpec(seed=5), cells=str(path), observation="portable")
    result = train(config, tmp_path / "out", progress=False)
    rows = pd.read_csv(tmp_path / "out" / "episodes.csv")
    trained = rows[rows["kind"] == "train"]
    assert len(trained) == 4 and len(rows) == 6  # the warm start, 4 training episodes, the deployment
    assert set(trained["steps"]) <= {26, 52}  # 06:00-19:00 in 30-min steps, one or two days
    assert len(set(rows["steps"])) == 2  # both cells drawn: the episodes differ in length
    deployed = result.out_dir / "deployment" / "metadata.json"
    assert '"start": "07-03"' in deployed.read_text(encoding="utf-8")  # deployed on the first train cell
    assert config.as_dict()["cells"] == str(path)
    assert "cells" not in TrainConfig().as_dict()


def test_bad_cell_settings_are_refused():
    with pytest.raises(ConfigError, match="give cells too"):
        TrainConfig(cell_days=(7, 14))
    with pytest.raises(ConfigError, match="cell_days must be"):
        TrainConfig(cells="default", cell_days=(14, 7))
