"""``tune_search(start_from=...)`` / ``vavlab search --start-from``: CMA-ES starts at a search.json's parameters.

The first evaluation of a search is its start point (the first generation's mean, injected as
member 0), so with ``start_from`` the history's first row must hold the file's parameters, not
the family's default start; a file of the other family, or a hindsight bound, is refused.
"""

from __future__ import annotations

import json
from dataclasses import replace

import pandas as pd
import pytest

from vavlab.cli import main
from vavlab.control.search import SearchRuleSettings
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec
from vavlab.tuning import tune_search

DAY = RunSpec(start="07-03", end="07-03")
#: A start point away from the default one, every parameter inside its bounds (CMA-ES moves a start
#: on a bound, such as the default valve of 1.0, just inside).
START = replace(SearchRuleSettings(), target_day=15.5, gain=0.6, economizer_limit=16.0, first_swt=10.0, valve=0.8)


def _search_json(path, settings=START, **extra):
    path.write_text(json.dumps({"parameters": settings.to_dict(), **extra}))
    return path


def test_the_first_evaluation_is_the_start_file(tmp_path):
    start = _search_json(tmp_path / "start.json")
    result = tune_search(tmp_path / "out", spec=DAY, budget=2, popsize=2, seed=0, start_from=start)
    hist = pd.read_parquet(tmp_path / "out" / "history.parquet")
    first = hist[(hist["generation"] == 0) & (hist["member"] == 0)].iloc[0]
    for name, value in START.to_dict().items():
        assert float(first[name]) == pytest.approx(value, abs=1e-9), name
    default = SearchRuleSettings().to_dict()
    assert float(first["target_day"]) != pytest.approx(default["target_day"])
    assert result.objective <= float(first["objective"]) + 1e-9  # the best is never worse than the start


def test_a_hindsight_bound_is_refused_as_a_start(tmp_path):
    start = _search_json(tmp_path / "start.json", hindsight=True)
    with pytest.raises(ConfigError, match="hindsight bound"):
        tune_search(tmp_path / "out", spec=DAY, budget=2, popsize=2, start_from=start)
    assert not (tmp_path / "out" / "history.parquet").exists()


def test_a_start_of_the_other_family_is_refused_on_the_cli(tmp_path, capsys):
    start = _search_json(tmp_path / "start.json")  # default family
    args = ["search", "--family", "precool", "--price", "dynamic", "--start", "07-03", "--end", "07-03"]
    args += ["--budget", "2", "--popsize", "2", "--quiet", "--start-from", str(start), "--out", str(tmp_path / "o")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "is of the default family, this search of the precool family" in err and "Traceback" not in err
