"""Pricing in sweep specs: ``price`` and ``demand_charge`` in [fixed] set every trial's cost
settings; without them (or with the defaults) the trials keep their ids."""

from __future__ import annotations

import pytest

from vavlab.spec import CostSettings
from vavlab.sweep import SweepSpecError, parse_spec

AXES = {"controller": ["a2006", "drl"], "seed": [0, 1]}


def test_price_and_demand_charge_set_every_trial(tmp_path):
    plain = parse_spec({"axes": AXES}, tmp_path).trials()
    priced = parse_spec({"axes": AXES, "fixed": {"price": "dynamic", "demand_charge": 12.5}}, tmp_path).trials()
    want = CostSettings(price="dynamic", demand_charge_usd_per_kw=12.5).to_dict()
    assert len(priced) == len(plain) == 4 and all(dict(t.cost) == want for t in priced)
    assert all("cost" not in t.inputs() for t in plain) and all(t.cost == {} for t in plain)
    assert not {t.trial_id for t in plain} & {t.trial_id for t in priced}
    # the defaults given explicitly are the default: the same trials
    same = parse_spec({"axes": AXES, "fixed": {"price": "constant", "demand_charge": 0}}, tmp_path).trials()
    assert [t.trial_id for t in same] == [t.trial_id for t in plain]
    # a preset may learn the cost objective
    drl = parse_spec(
        {
            "axes": {"controller": ["drl"], "preset": ["c"]},
            "fixed": {"price": "dynamic"},
            "presets": {"c": {"objective": "cost"}},
        },
        tmp_path,
    ).trials()
    assert drl[0].train == {"objective": "cost"} and drl[0].cost["price"] == "dynamic"


def test_a_tariff_file_is_identified_by_its_content(tmp_path):
    tariff = tmp_path / "tariff.csv"
    tariff.write_text("hour,price_usd_per_kwh\n" + "".join(f"{h},0.1\n" for h in range(8760)), encoding="utf-8")
    first = parse_spec({"fixed": {"price": "tariff.csv"}}, tmp_path).trials()[0]
    assert first.cost["price"] == str(tariff.resolve()) and first.inputs()["cost"]["price"] == "file"
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    (moved / "tariff.csv").write_bytes(tariff.read_bytes())
    assert parse_spec({"fixed": {"price": "tariff.csv"}}, moved).trials()[0].trial_id == first.trial_id
    tariff.write_text("hour,price_usd_per_kwh\n" + "".join(f"{h},0.2\n" for h in range(8760)), encoding="utf-8")
    assert parse_spec({"fixed": {"price": "tariff.csv"}}, tmp_path).trials()[0].trial_id != first.trial_id


@pytest.mark.parametrize(
    ("fixed", "words"),
    [
        ({"price": "nosuch.csv"}, "neither one of constant, dynamic, highly_dynamic nor an existing CSV"),
        ({"price": 0.1}, "is not a price. Fix"),
        ({"demand_charge": -1.0}, "demand_charge_usd_per_kw must be a number >= 0"),
        ({"cost": 1}, "unknown key"),
    ],
)
def test_bad_pricing_names_the_fix(fixed, words, tmp_path):
    with pytest.raises(SweepSpecError, match=words):
        parse_spec({"fixed": fixed}, tmp_path)
