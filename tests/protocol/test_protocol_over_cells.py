"""The protocol over a cell set: validation and test periods from the set, learned rows on the same set.

No simulation: the planning (:func:`vavlab.protocol.run.cell_periods`), the refusals (two
validation cells, a learned row over another set, ``--cells`` with ``--test``) and the
``portable`` preset's settings.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from vavlab.cli import main
from vavlab.errors import ConfigError
from vavlab.protocol.run import _check_rows_cells, _typed_override, cell_period_name, cell_periods
from vavlab.rl.presets import preset

TOML = """
[variants]
glazed = {{ window_to_wall_ratio = 0.35, window_shgc = 0.5 }}

[[train]]
weather = "chicago"
building = "small-office"
period = "07-01..07-03"

[[validation]]
weather = "sterling"
building = "glazed"
{validation}

[[test]]
weather = ["tampa", "golden"]
building = "{building}"
period = "07-06..07-07"
"""


def _write(tmp_path: Path, validation: str = 'period = "08-01..08-02"', building: str = "model.idf") -> Path:
    (tmp_path / "model.idf").write_text("! a model file\n")
    path = tmp_path / "cells.toml"
    path.write_text(TOML.format(validation=validation, building=building))
    return path


def test_cell_periods_give_the_validation_cell_and_named_test_cells(tmp_path):
    validation, tests = cell_periods(_write(tmp_path), buildings=tmp_path, work_dir=tmp_path / "work")
    assert (validation.start, validation.end) == ("08-01", "08-02")
    assert Path(validation.weather).name == "USA_VA_Sterling-Washington.Dulles.Intl.AP.724030_TMY3.epw"
    assert Path(validation.building).parent == tmp_path / "work" / "buildings"  # the glazed variant, written
    assert "Window" in Path(validation.building).read_text() and validation.sizing == "ach"
    assert sorted(tests) == ["golden_model_07-06..07-07", "tampa_model_07-06..07-07"]
    tampa = tests["tampa_model_07-06..07-07"]
    assert Path(tampa.building) == (tmp_path / "model.idf").resolve() and (tampa.start, tampa.end) == ("07-06", "07-07")
    assert Path(tampa.weather).name == "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"


def test_the_protocol_needs_exactly_one_validation_cell(tmp_path):
    two = _write(tmp_path, validation='periods = ["08-01..08-02", "08-10..08-11"]')
    with pytest.raises(ConfigError, match="one validation cell; cell set .* has 2"):
        cell_periods(two, buildings=tmp_path, work_dir=tmp_path / "work")


def test_cell_names_become_period_names():
    assert cell_period_name("san-francisco/5ZoneAirCooled/07-01..07-31") == "san-francisco_5ZoneAirCooled_07-01..07-31"
    assert cell_period_name("tampa/a b+c") == "tampa_a_b_c"


def test_a_learned_row_over_another_cell_set_is_refused(tmp_path):
    mine = _write(tmp_path)
    _check_rows_cells(["vavlab", ("portable", {"cells": str(mine)})], mine)  # the home row and the same set
    with pytest.raises(ConfigError, match="trains over cell set default, the protocol tests on"):
        _check_rows_cells(["portable"], mine)  # the preset's own default set


def test_cell_days_override_is_a_pair_of_days():
    assert _typed_override("cell_days", "7/10") == (7, 10)
    assert _typed_override("cell_days", "3-5") == (3, 5)


def test_cli_refuses_cells_with_test_periods(tmp_path, capsys):
    code = main(["protocol", "--cells", "default", "--test", "x=07-01..07-02", "--out", str(tmp_path / "p")])
    assert code == 2
    err = capsys.readouterr().err
    assert "--cells gives the validation and test cells, so --test would not apply" in err and "Traceback" not in err
    assert main(["protocol", "--buildings", str(tmp_path), "--out", str(tmp_path / "q")]) == 2
    assert "--buildings is the folder of a cell set's model files" in capsys.readouterr().err


def test_portable_preset_is_g36_residual_over_the_default_cells():
    c = preset("portable").config()
    assert (c.observation, c.actions, c.residual, c.residual_prior) == ("portable", "g36", True, "g36")
    assert c.cells == "default" and c.cell_days == (7, 10) and c.episodes == 10
    assert c.residual_spec().scale == (2.0, 3.0, 1.0)  # the whole g36 bounds: SAT ±2 K, CHW ±3 K, zone ±1 K
