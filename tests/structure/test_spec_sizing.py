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
