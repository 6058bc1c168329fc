"""Sweep specs: expansion into trials, clear errors, and the bootstrap CI of the summary."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binom

from vavlab.cli import main
from vavlab.energyplus.install import default_weather_path
from vavlab.sweep import SweepSpecError, parse_spec
from vavlab.sweep.summary import median_ci


def test_axes_product_without_repeating_baselines_per_preset():
    spec = parse_spec(
        {
            "axes": {"controller": ["a2006", "g36", "drl"], "preset": ["short", "long"], "seed": [0, 1, 2]},
            "fixed": {"period": "07-03..07-04"},
            "presets": {"short": {"episodes": 2}, "long": {"episodes": 4}},
        }
    )
    trials = spec.trials()
    # 2 baselines x 3 seeds (presets do not apply) + drl x 2 presets x 3 seeds
    assert len(trials) == 2 * 3 + 2 * 3
    drl = [t for t in trials if t.controller == "drl"]
    assert {(t.preset, t.train["episodes"]) for t in drl} == {("short", 2), ("long", 4)}
    assert all(t.preset is None and not t.train for t in trials if t.controller != "drl")
    assert len({t.trial_id for t in trials}) == len(trials)
    assert [t.trial_id for t in trials] == [t.trial_id for t in spec.trials()]  # stable names
    assert all((t.start, t.end) == ("07-03", "07-04") for t in trials)


def test_drl_without_preset_uses_the_papers_settings():
    (trial,) = parse_spec({"axes": {"controller": ["drl"]}}).trials()
    assert trial.preset == "paper" and dict(trial.train) == {}


def test_trial_identity_follows_the_file_contents(tmp_path):
    epw = tmp_path / "w.epw"
    epw.write_bytes(default_weather_path().read_bytes())
    spec = {"axes": {"weather": ["w.epw"]}}
    before = parse_spec(spec, tmp_path).trials()[0]
    assert before.weather == str(epw.resolve()) and before.weather_label == "w"
    epw.write_bytes(default_weather_path().read_bytes() + b"\n")
    after = parse_spec(spec, tmp_path).trials()[0]
    assert after.trial_id != before.trial_id


@pytest.mark.parametrize(
    "data, words",
    [
        ({"axis": {}}, "unknown top-level key"),
        ({"axes": {"colour": ["red"]}}, "unknown key(s) ['colour'] in [axes]"),
        ({"axes": {"controller": ["pid"]}}, "controller 'pid'"),
        ({"axes": {"controller": "a2006"}}, "must be a non-empty list"),
        ({"axes": {"seed": [0]}, "fixed": {"seed": 1}}, "both in [axes] and [fixed]"),
        ({"fixed": {"period": "07-05..07-03"}}, "before start"),
        ({"fixed": {"period": "02-30..03-01"}}, "not a calendar date"),
        ({"fixed": {"period": "July"}}, "MM-DD..MM-DD"),
        ({"axes": {"weather": ["nowhere.epw"]}}, "weather file 'nowhere.epw' not found"),
        ({"axes": {"building": ["nowhere.idf"]}}, "building file 'nowhere.idf' not found"),
        ({"axes": {"controller": ["drl"], "preset": ["fast"]}}, "preset 'fast' is not defined"),
        ({"axes": {"controller": ["a2006"], "preset": ["p"]}, "presets": {"p": {}}}, 'need controller "drl"'),
        ({"axes": {"controller": ["drl"]}, "presets": {"p": {"start": "07-01"}}}, "come from the sweep's axes"),
        ({"axes": {"controller": ["drl"]}, "presets": {"p": {"episodes": 1}}}, "episodes must be >= 2"),
        ({"axes": {"seed": [-1]}}, "non-negative integer"),
    ],
)
def test_bad_specs_name_the_problem(data, words, tmp_path):
    with pytest.raises(SweepSpecError) as info:
        parse_spec(data, tmp_path)
    assert words in str(info.value)


def test_cli_bad_spec_exits_2_without_traceback(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('[axes]\ncontroller = ["pid"]\n')
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "controller 'pid'" in err and "Traceback" not in err
    assert main(["sweep", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "does not exist" in capsys.readouterr().err
    spec.write_text("[axes\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o")]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--address", "auto"]) == 2
    assert "--address is for --engine ray" in capsys.readouterr().err


def test_median_ci_matches_the_exact_bootstrap_distribution():
    # Percentile bootstrap of the median of 1..7: the resampled median is <= k with probability
    # P(Binomial(7, k/7) >= 4) (at least 4 of the 7 draws <= k). Exact 2.5 % and 97.5 % quantiles:
    x = np.arange(1.0, 8.0)
    cdf = [binom.sf(3, 7, k / 7) for k in range(1, 8)]
    low = x[next(i for i, c in enumerate(cdf) if c >= 0.025)]
    high = x[next(i for i, c in enumerate(cdf) if c >= 0.975)]
    assert (low, high) == (2.0, 6.0)
    assert median_ci(x) == (low, high)
    assert all(np.isnan(median_ci(x[:4])))  # fewer than 5 seeds: no CI
    assert median_ci(np.full(5, 3.5)) == (3.5, 3.5)


def test_progress_counts_done_running_failed():
    from vavlab.parallel import TrialProgress

    trials = parse_spec({"axes": {"seed": [0, 1, 2]}}).trials()
    bar = TrialProgress(total=4, desc="vavlab sweep", skipped=1, enabled=True)
    bar.start(trials[0])
    bar.start(trials[1])
    assert (bar.bar.n, bar.running, bar.failed) == (1, 2, 0)
    bar.done(trials[0], {"status": "done"})
    bar.done(trials[1], {"status": "failed", "error": "boom"})
    assert (bar.bar.n, bar.running, bar.failed) == (3, 0, 1)
    assert "running 0, failed 1" in str(bar.bar)
    bar.close()
