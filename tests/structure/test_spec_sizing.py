"""Plant sizing in the run spec and on the command line (issue 15, item 1)."""

from __future__ import annotations

import pytest

from vavlab.cli import build_parser
from vavlab.cli.common import sizing_fields
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec


def test_auto_is_the_documented_ach_design_for_the_small_office_and_loads_for_any_building():
    assert RunSpec().sizing == "auto"
    assert RunSpec().sizing_method == "ach"  # the paper's documented 4/6 ACH design
    assert RunSpec(building="my.idf").sizing_method == "loads"
    assert RunSpec(building="my.idf", sizing="ach", ach=5).sizing_method == "ach"
    assert RunSpec(sizing="loads").sizing_method == "loads"


def test_sizing_fields_travel_whole_through_the_metadata():
    spec = RunSpec(building="b.idf", sizing="ach", ach=5)
    assert spec.ach == 5.0 and isinstance(spec.ach, float)
    assert RunSpec.from_dict(spec.to_dict()) == spec
    assert hash(spec) != hash(RunSpec(building="b.idf", sizing="ach", ach=6))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sizing": "peak"}, r"sizing must be one of \('auto', 'loads', 'ach'\), got 'peak'"),
        ({"sizing": "ach", "ach": 0}, r"ach must be a number of air changes per hour > 0, got 0"),
        ({"sizing": "ach", "ach": True}, r"ach must be a number"),
        ({"sizing": "loads", "ach": 4}, r"ach is given but the plant is sized from the building's loads. Fix"),
        ({"building": "b.idf", "ach": 4}, r"ach is given but the plant is sized from the building's loads"),
    ],
)
def test_bad_sizing_is_a_clear_error(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        RunSpec(**kwargs)


@pytest.mark.parametrize("command", ["simulate", "train"])
def test_cli_sizing_arguments(command):
    parser = build_parser()
    args = parser.parse_args([command, "--out", "x", "--ach", "5"])
    assert sizing_fields(args) == {"sizing": "ach", "ach": 5.0}  # --ach alone sizes by air changes
    args = parser.parse_args([command, "--out", "x", "--sizing", "loads"])
    assert sizing_fields(args) == {"sizing": "loads", "ach": None}
    args = parser.parse_args([command, "--out", "x"])
    assert sizing_fields(args) == {"sizing": None, "ach": None}  # RunSpec's default (auto)
    with pytest.raises(SystemExit):
        parser.parse_args([command, "--out", "x", "--sizing", "peak"])


def test_cli_refuses_ach_with_loads_sizing(tmp_path, capsys):
    from vavlab.cli import main

    rc = main(["simulate", "--out", str(tmp_path / "o"), "--sizing", "loads", "--ach", "4", "--quiet"])
    assert rc == 2
    assert "ach is given but the plant is sized from the building's loads" in capsys.readouterr().err


def test_chiller_fields_travel_and_are_left_out_at_their_defaults():
    from vavlab.hvac.chiller import DEFAULT_CHILLER
    from vavlab.spec import DEFAULT_CHILLER as SPEC_DEFAULT

    assert SPEC_DEFAULT == DEFAULT_CHILLER  # spec cannot import hvac: the two must agree
    default = RunSpec()
    assert "chiller" not in default.to_dict() and "chiller_extrapolate" not in default.to_dict()
    # the default spec serialises as before the fields existed (its stage/trial hashes are kept)
    assert set(default.to_dict()) == {f for f in RunSpec.__dataclass_fields__} - {
        "cost",
        "chiller",
        "chiller_extrapolate",
        "climate_zone",
        "economizer_high_limit",
    }
    spec = RunSpec(chiller="trane-cgam20", chiller_extrapolate=True)
    d = spec.to_dict()
    assert d["chiller"] == "trane-cgam20" and d["chiller_extrapolate"] is True
    assert RunSpec.from_dict(d) == spec and RunSpec.from_dict(default.to_dict()) == default
    with pytest.raises(ValueError, match="chiller must be the name"):
        RunSpec(chiller="")
    with pytest.raises(ValueError, match="chiller_extrapolate must be True or False"):
        RunSpec(chiller_extrapolate="yes")


def test_system_config_takes_the_chiller_of_the_spec():
    from vavlab.env.run import PlantSizing

    cfg = PlantSizing("ach").system_config(60.0, RunSpec(chiller="york-ylaa0091he", chiller_extrapolate=True))
    assert cfg.chiller == "york-ylaa0091he" and cfg.chiller_clamp_to_data is False
    cfg0 = PlantSizing("ach").system_config(60.0)
    assert cfg0.chiller == "carrier-30rb100" and cfg0.chiller_clamp_to_data is True
    # a closed loop built without a spec clamps too (the data-backed default, as EnergyPlus)
    from vavlab.env.system import SystemConfig

    assert SystemConfig().chiller == "carrier-30rb100" and SystemConfig().chiller_clamp_to_data is True


def test_simulate_chiller_options():
    from vavlab.cli.common import spec_from_args

    args = build_parser().parse_args(["simulate", "--chiller", "trane-cgam20", "--chiller-extrapolate", "--out", "x"])
    spec = spec_from_args(args)
    assert spec.chiller == "trane-cgam20" and spec.chiller_extrapolate is True
    plain = spec_from_args(build_parser().parse_args(["simulate", "--out", "x"]))
    assert plain == RunSpec(start=plain.start, end=plain.end, seed=plain.seed)
