"""RunSpec (one run specification, one date parser), the action space, the error root and the CLI's exit code 2."""

from __future__ import annotations

import json
from datetime import date

import pytest

from vavlab.cli import main
from vavlab.control.hybrid import SupervisoryActionSpace
from vavlab.controllers import canonical_name, make_controller
from vavlab.energyplus.errors import EnergyPlusRunError, UnknownNameError
from vavlab.errors import ConfigError, VavlabError
from vavlab.extract.rules import action_specs
from vavlab.hvac.chiller import X_RANGE
from vavlab.spec import Period, RunSpec, parse_month_day


def test_parse_month_day_one_grammar():
    assert parse_month_day("07-01") == date(2017, 7, 1)
    assert parse_month_day(" 7-4 ") == date(2017, 7, 4)
    for bad in ("7/1", "July", "07-01-2017", ""):
        with pytest.raises(ConfigError, match="is not in MM-DD form"):
            parse_month_day(bad)
    with pytest.raises(ConfigError, match="is not a calendar date"):
        parse_month_day("02-29")  # 2017, the model year, is not a leap year
    with pytest.raises(ValueError):  # ConfigError is also a ValueError
        parse_month_day("13-01")


def test_run_spec_round_trip_and_checks():
    spec = RunSpec(
        start="07-03",
        end="07-05",
        weather="/x/w.epw",
        hvac_step_s=30.0,
        timesteps_per_hour=6,
        forecast_noise_std=0.5,
        seed=4,
    )
    data = json.loads(json.dumps(spec.to_dict()))  # as metadata.json holds it
    assert RunSpec.from_dict(data) == spec
    with pytest.raises(ConfigError, match="does not have exactly the fields"):
        RunSpec.from_dict({k: v for k, v in data.items() if k != "seed"})
    with pytest.raises(ConfigError, match="does not have exactly the fields"):
        RunSpec.from_dict({**data, "episodes": 3})
    assert spec.replace(start=None, end="07-06").end == "07-06" and spec.replace(start=None).start == "07-03"
    assert spec.period == Period("07-03", "07-05")
    assert (spec.period.first, spec.period.last) == (date(2017, 7, 3), date(2017, 7, 5))
    with pytest.raises(ConfigError, match="end date 07-02 is before start date 07-05"):
        RunSpec(start="07-05", end="07-02")
    with pytest.raises(ConfigError, match="timesteps_per_hour must be one of"):
        RunSpec(timesteps_per_hour=7)
    with pytest.raises(ConfigError, match="hvac_step_s must be > 0"):
        RunSpec(hvac_step_s=0.0)
    assert RunSpec(weather="/nowhere/x.epw").weather_available().weather is None


def test_action_space_is_the_one_definition():
    space = SupervisoryActionSpace(min_oa_damper=0.19)
    # the SWT bounds are the chiller curves' leaving-water range, 4–15 °C (paper Table 2)
    assert (space.swt_low, space.swt_high) == X_RANGE == (4.0, 15.0)
    assert space.low.tolist() == pytest.approx([4.0, 0.19, 0.0]) and space.high.tolist() == [15.0, 1.0, 1.0]
    assert space.quantize_valve(0.34) == pytest.approx(0.3) and space.quantize_valve(0.36) == pytest.approx(0.4)
    specs = action_specs(0.19)  # rule extraction's ranges come from the same space
    assert (specs["swt"].low, specs["swt"].high, specs["valve"].step) == (4.0, 15.0, 0.1)
    assert specs["damper"].low == pytest.approx(0.19)


def test_error_root():
    assert issubclass(ConfigError, ValueError) and issubclass(ConfigError, VavlabError)
    assert issubclass(EnergyPlusRunError, VavlabError) and issubclass(UnknownNameError, VavlabError)
    assert issubclass(UnknownNameError, LookupError)  # the builtin it replaced is kept


def test_rules_is_the_one_name_re_an_alias():
    assert canonical_name("re") == canonical_name(" Rules ") == "rules"
    with pytest.raises(ConfigError, match="controller 'rules' needs a rules file"):
        make_controller("re")
    with pytest.raises(ConfigError, match="unknown controller 'pid'"):
        make_controller("pid")


def test_cli_prints_vavlab_errors_with_exit_code_2(tmp_path, capsys, monkeypatch):
    import vavlab.env.run

    def fails(*args, **kwargs):
        # neither a ValueError nor a RuntimeError: before the error root, a traceback
        raise UnknownNameError("Zone Mean Air Temp", ["Zone Mean Air Temperature"], hint="Fix: use a listed name")

    monkeypatch.setattr(vavlab.env.run, "simulate", fails)
    assert main(["simulate", "--controller", "a2006", "--quiet", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "vavlab simulate: error:" in err and "Fix: use a listed name" in err and "Traceback" not in err
    assert main(["simulate", "--controller", "re", "--out", str(tmp_path)]) == 2
    assert "needs --rules" in capsys.readouterr().err
    assert main(["simulate", "--start", "7/1", "--out", str(tmp_path)]) == 2
    assert "start date '7/1' is not in MM-DD form" in capsys.readouterr().err
