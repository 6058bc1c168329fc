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


#: Controllers that need a trained model file (``model=PATH``).
LEARNED = ("drl", "rules")


def make_controller(name: str, **kwargs: Any) -> Controller:
    """Make a controller by name, passing ``kwargs`` to it.

    ``"a2006"`` and ``"g36"`` take their own keyword arguments; ``"drl"`` needs
    ``model=PATH`` (a SAC zip from ``vavlab train``) and accepts ``base=`` (see
    :func:`vavlab.rl.policy.drl_controller`).

    Raises
    ------
    ValueError
        Unknown name (the message lists the known ones), or ``drl`` without ``model``.
    """
    key = name.strip().lower()
    if key == "drl":
        model = kwargs.pop("model", None)
        if model is None:
            raise ValueError("controller 'drl' needs a trained model. Fix: pass model=PATH "
                             "(--model DIR/model.zip), e.g. from `vavlab train --out DIR`")
        from vavlab.rl.policy import drl_controller  # torch is imported only when needed

        return drl_controller(model, **kwargs)
    if key == "rules":
        rules = kwargs.pop("rules", None)
        if rules is None:
            raise ValueError("controller 'rules' needs a rules file. Fix: pass rules=PATH "
                             "(--rules DIR/rules.json), e.g. from `vavlab extract --out DIR`")
        from vavlab.extract import rules_controller

        return rules_controller(rules, **kwargs)
    if key not in BASELINES:
        known = ", ".join(sorted(BASELINES))
        raise ValueError(f"unknown controller '{name}'. Fix: choose one of {known} "
                         "(or drl with model=PATH, rules with rules=PATH)")
    return BASELINES[key](**kwargs)
