"""The building a trained model or a rule book was made on, and the check when it is deployed.

A SAC ``model.zip`` (entry :data:`MODEL_ENTRY`) and a ``rules.json`` (``metadata.building``)
carry a :func:`building_record`: the zone names in the plant's order and the names of the
observation vector (:func:`vavlab.env.observation.observation_names`); a model's record also
names its action set (``"actions"``, :data:`vavlab.control.hybrid.ACTION_SETS`; records written
before it was recorded are read by the model's action count). :func:`match_building`
compares it with the building a controller is reset on: the same zones (case-insensitive, in
order) pass; other zones are an error naming both zone lists and the fix, unless
``allow_other_building`` is set, when zones of an equal count are mapped by their order and a
:class:`OtherBuildingWarning` says so. A record of the ``"portable"`` observation (zone
aggregates, :data:`vavlab.env.observation.PORTABLE_NAMES`) reads no zone by name and passes on
any building, whatever its zones.
"""

from __future__ import annotations

import json
import warnings
import zipfile
from pathlib import Path
from typing import Any

from vavlab.env.observation import is_portable_record, observation_names
from vavlab.errors import ConfigError, ModelCompatibilityError
from vavlab.hvac.types import PlantDesign

SCHEMA = "vavlab.building/1"
#: Name of the building record inside a SAC model zip (SB3 ignores entries it does not know).
MODEL_ENTRY = "vavlab_building.json"


class OtherBuildingError(ModelCompatibilityError, ConfigError):
    """A model or rule book deployed on a building with other zones."""


class OtherBuildingWarning(UserWarning):
    """A model or rule book deployed on another building, its zones mapped by order."""


def building_record(
    design: PlantDesign,
    *,
    building: str | None = None,
    observation: str = "paper",
    residual: dict[str, Any] | None = None,
    actions: str | None = None,
) -> dict[str, Any]:
    """The record of the building of ``design``: zones, observation layout (of the ``observation``
    variant the model was trained with), model file (``building``), for a residual policy its
    prior and scales (``residual``, :meth:`vavlab.rl.residual.ResidualSpec.as_dict`) and the
    action set of a model (``actions``, e.g. ``"g36"``; None: not recorded)."""
    record: dict[str, Any] = {
        "schema": SCHEMA,
        "building": building,
        "zones": list(design.zones),
        "observation": observation_names(design, observation),
    }
    if residual is not None:
        record["residual"] = residual
    if actions is not None:
        record["actions"] = str(actions)
    return record


def write_model_record(model_zip: str | Path, record: dict[str, Any]) -> None:
    """Add ``record`` to a SAC model zip as :data:`MODEL_ENTRY` (replacing none: write it once)."""
    with zipfile.ZipFile(model_zip, "a") as zf:
        zf.writestr(MODEL_ENTRY, json.dumps(record, indent=1))


def read_model_record(model_zip: str | Path) -> dict[str, Any] | None:
    """The building record of a SAC model zip (None for a zip without one, e.g. an older vavlab's)."""
    with zipfile.ZipFile(model_zip) as zf:
        if MODEL_ENTRY not in zf.namelist():
            return None
        data = json.loads(zf.read(MODEL_ENTRY).decode("utf-8"))
    return data if isinstance(data, dict) else None


def match_building(
    record: dict[str, Any] | None,
    design: PlantDesign,
    *,
    what: str,
    allow_other_building: bool = False,
) -> dict[str, str]:
    """Zone map (recorded name -> this building's name) for deploying ``what`` on ``design``.

    Parameters
    ----------
    record : dict or None
        :func:`building_record` of the model or rules (None, or a record of the ``"portable"``
        observation: nothing checked, the identity map on this building's zones).
    design : PlantDesign
        The building the controller runs on.
    what : str
        What is deployed, for messages (e.g. ``"DRL model /x/model.zip"``).
    allow_other_building : bool
        Map other zones by their order (same count) instead of refusing them.

    Raises
    ------
    OtherBuildingError
        Other zones and ``allow_other_building`` not set, or zone counts that differ.
    """
    here = list(design.zones)
    if record is None or is_portable_record(record):  # portable: no zone is read by name
        return {z: z for z in here}
    recorded = [str(z) for z in record.get("zones", [])]
    if [z.lower() for z in recorded] == [z.lower() for z in here]:
        return dict(zip(recorded, here))
    src = f" ({record['building']})" if record.get("building") else ""
    head = (
        f"the {what} was made on a building{src} with {len(recorded)} zones {recorded}; this building has "
        f"{len(here)} zones {here}"
    )
    if len(recorded) != len(here):
        raise OtherBuildingError(
            f"{head}. Fix: use one made on this building (train or extract on it); zones cannot be mapped "
            "by order when their number differs"
        )
    if not allow_other_building:
        raise OtherBuildingError(
            f"{head}. Fix: use one made on this building (train or extract on it), or pass "
            "--allow-other-building (allow_other_building=True) to map the zones by their order"
        )
    pairs = ", ".join(f"{a} -> {b}" for a, b in zip(recorded, here))
    warnings.warn(
        f"--allow-other-building: the {what} was made on other zones; mapped by order: {pairs}",
        OtherBuildingWarning,
        stacklevel=2,
    )
    return dict(zip(recorded, here))


def rename_zone_feature(name: str, zone_map: dict[str, str]) -> str:
    """``"zat:OLD [°C]"`` -> ``"zat:NEW [°C]"`` by ``zone_map`` (other names unchanged)."""
    head, sep, rest = name.partition(":")
    if not sep:
        return name
    zone, space, unit = rest.rpartition(" [")
    if not space or zone not in zone_map:
        return name
    return f"{head}:{zone_map[zone]} [{unit}"
