"""``--price``, ``--demand-charge`` and ``--objective`` of train, search and protocol: one
definition (vavlab.cli.common), the RunSpec cost of every run the command makes."""

from __future__ import annotations

import pytest

from vavlab.cli.common import spec_from_args
from vavlab.cli.parser import build_parser
from vavlab.spec import CostSettings


@pytest.mark.parametrize("command", ["simulate", "train", "search"])
def test_cost_options_set_the_run_spec(command, tmp_path):
    argv = [command, "--out", str(tmp_path), "--price", "highly_dynamic", "--demand-charge", "9.5"]
    args = build_parser().parse_args(argv)
    spec = spec_from_args(args)
    assert spec.cost == CostSettings(price="highly_dynamic", demand_charge_usd_per_kw=9.5)
    plain = spec_from_args(build_parser().parse_args([command, "--out", str(tmp_path)]))
    assert plain.cost == CostSettings() and "cost" not in plain.to_dict()


@pytest.mark.parametrize("command", ["train", "search", "protocol"])
def test_objective_choices_and_default(command, tmp_path, capsys):
    parser = build_parser()
    assert parser.parse_args([command, "--out", str(tmp_path)]).objective == "energy"
    assert parser.parse_args([command, "--out", str(tmp_path), "--objective", "cost"]).objective == "cost"
    with pytest.raises(SystemExit):
        parser.parse_args([command, "--out", str(tmp_path), "--objective", "money"])
    assert "invalid choice: 'money'" in capsys.readouterr().err


def test_a_tariff_path_is_made_absolute(tmp_path, monkeypatch):
    (tmp_path / "t.csv").write_text("hour,price_usd_per_kwh\n0,0.1\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    args = build_parser().parse_args(["train", "--out", "o", "--price", "t.csv"])
    assert spec_from_args(args).cost.price == str((tmp_path / "t.csv").resolve())
