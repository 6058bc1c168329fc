"""A self-check of the per-step modules: one fixed plant state recorded and read back.

``import vavlab`` runs :func:`check_recording` before the first per-step module is used when
the installation holds compiled ones (``vavlab.COMPILED_MODULES``); if it fails, vavlab runs
the interpreted modules instead, with one warning. The check is deliberately independent of
the code it checks: which fields hold one value per zone is read from the values themselves
(a NumPy array), not from the recorder's tables or from annotations.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from vavlab.env.record import AVERAGED, plant_columns, plant_row
from vavlab.hvac.types import PER_ZONE_FIELDS, PlantState

#: Two zones, so that a per-zone field read as one value (or zones swapped) shows.
ZONES = ("core", "perimeter")


def fixed_state() -> PlantState:
    """A plant state with a distinct value in every field (two zones)."""
    kw: dict[str, object] = {}
    for k, f in enumerate(fields(PlantState)):
        if f.name in PER_ZONE_FIELDS:
            kw[f.name] = np.array([0.25 + k, 0.5 + k])
        else:
            kw[f.name] = 1.0 + k / 8.0
    return PlantState(**kw)  # type: ignore[arg-type]


def check_recording() -> None:
    """Record :func:`fixed_state` as the recorder does and compare every column with the state.

    Raises
    ------
    AssertionError
        naming the first column that differs (a wrong column set, a per-zone field taken for
        one value, a value in the wrong column).
    """
    state = fixed_state()
    columns = plant_columns(ZONES)
    row, full = plant_row(state, len(ZONES))
    expected: dict[str, float] = {}
    for f in fields(PlantState):
        if f.name in AVERAGED:
            continue
        value = getattr(state, f.name)
        if isinstance(value, np.ndarray):
            for zone, v in zip(ZONES, value.tolist()):
                expected[f"{f.name}:{zone}"] = float(v)
        else:
            expected[f.name] = float(value)
    sampled = columns[: len(columns) - len(AVERAGED)]
    if not full or sampled != list(expected) or columns[len(sampled) :] != list(AVERAGED):
        raise AssertionError(f"recorder columns {columns} (all zones: {full}), expected {[*expected, *AVERAGED]}")
    if len(row) != len(sampled):
        raise AssertionError(f"recorder row of {len(row)} values for {len(sampled)} columns")
    for name, got in zip(sampled, row):
        if got != expected[name]:
            raise AssertionError(f"recorder column {name!r}: {got!r}, the state holds {expected[name]!r}")
