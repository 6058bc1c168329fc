"""Controllers by name, for the command line and the study."""

from __future__ import annotations

from typing import Any

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import Controller
from vavlab.control.g36 import Guideline36Controller

#: Baseline controllers constructible from a name alone.
BASELINES: dict[str, type[Controller]] = {
    "a2006": ASHRAE2006Controller,
    "g36": Guideline36Controller,
}


def make_controller(name: str, **kwargs: Any) -> Controller:
    """Make a controller by name (``"a2006"`` or ``"g36"``), passing ``kwargs`` to it.

    Raises
    ------
    ValueError
        Unknown name; the message lists the known ones.
    """
    key = name.strip().lower()
    if key not in BASELINES:
        known = ", ".join(sorted(BASELINES))
        raise ValueError(f"unknown controller '{name}'. Fix: choose one of {known}")
    return BASELINES[key](**kwargs)
