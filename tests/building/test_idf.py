"""IDF toolkit: parsing, lookup, editing, writing."""

from __future__ import annotations

import pytest

from vavlab.building.idf import Idf, IdfSyntaxError, parse_idf

SAMPLE = """! a header comment
! second line

  Version,9.6;  ! trailing comment
  Zone,
    Core_ZN,                 !- Name
    0.0;                     !- Direction of Relative North {deg}
  zone,Attic,0;
  Schedule:Compact, ALWAYS_ON, On/Off, Through: 12/31, For: AllDays, Until: 24:00,1;
  Timestep,6;
"""


def test_parse_fields_comments_and_header():
    idf = parse_idf(SAMPLE)
    assert idf.header == ["! a header comment", "! second line"]
    assert [o.cls for o in idf] == ["Version", "Zone", "zone", "Schedule:Compact", "Timestep"]
    assert idf.by_class("ZONE")[1].fields == ["Attic", "0"]
    sched = idf.find("schedule:compact", "always_on")
    assert sched.fields == ["ALWAYS_ON", "On/Off", "Through: 12/31", "For: AllDays", "Until: 24:00", "1"]
    assert idf.find("Zone", "missing") is None


def test_edit_and_write_round_trip():
    idf = parse_idf(SAMPLE)
    removed = idf.remove_classes("timestep", "VERSION")
    assert [o.cls for o in removed] == ["Version", "Timestep"]
    zone = idf.find("Zone", "core_zn")
    zone.set(6, 3)  # multiplier, beyond the written fields: padded with blanks
    assert zone.fields == ["Core_ZN", "0.0", "", "", "", "", "3"]
    idf.add("Timestep", 12, notes=["Number of Timesteps per Hour"])
    again = parse_idf(idf.to_text())
    assert again.objects == idf.objects
    assert again.header == idf.header


def test_values_that_would_break_the_syntax_are_refused():
    idf = Idf()
    with pytest.raises(ValueError, match="contains one of , ; !"):
        idf.add("Zone", "a;b")


def test_unterminated_object_is_a_syntax_error():
    with pytest.raises(IdfSyntaxError, match=r"line 2 \('Zone,  Core'\) has no terminating ';'"):
        parse_idf("Version,25.2;\nZone,\n  Core\n")


def test_invalid_class_name_is_a_syntax_error():
    with pytest.raises(IdfSyntaxError, match="invalid class name"):
        parse_idf("<html><body>not a model</body></html>;")


def test_round_trip_of_the_reference_model(reference_idf, tmp_path):
    idf = Idf.read(reference_idf)
    # 456 objects: the count of ";" outside comments (sed "s/!.*//" | tr -cd ";" | wc -c)
    assert len(idf) == 456
    out = idf.write(tmp_path / "copy.idf")
    again = Idf.read(out)
    assert again.objects == idf.objects
    assert again.header == idf.header
    assert len(again.by_class("BuildingSurface:Detailed")) == 43
    assert not list(tmp_path.glob("*.tmp"))
