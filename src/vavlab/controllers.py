"""The composition root: controller names become controller objects here, and only here.

The command line and the study name controllers by text (``"a2006"``, ``"g36"``,
``"reference"``, ``"search"``, ``"drl"``, ``"rules"``); every library function below this module takes a
:class:`~vavlab.control.base.Controller` object.

Fixed-offset baselines: ``"a2006+0.5K"``, ``"g36+1K"`` (or ``make_controller("g36",
zone_offset=0.5)``) are the baseline with its occupied zone cooling setpoint moved by a fixed
offset [K] (24 + 0.5 = 24.5 °C), within ±1 K so that it stays inside the 23–25 °C comfort band;
they are the comparison for a learned offset (the ``"extended"`` action set). Their KPIs keep
the fixed 23–25 °C band. This module sits above ``rl`` and
``extract`` (it builds their controllers) and below ``study`` and ``cli``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import Controller
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import HybridController
from vavlab.control.offset import OFFSET_BASELINES, check_zone_offset, offset_name, parse_offset_name
from vavlab.control.reference import ReferenceController
from vavlab.control.search import SearchController
from vavlab.errors import ConfigError

__all__ = [  # the offset names: vavlab.control.offset's
    "ALIASES",
    "BASELINES",
    "LEARNED",
    "OFFSET_BASELINES",
    "RULES",
    "canonical_name",
    "check_zone_offset",
    "deployment_teacher",
    "make_controller",
    "offset_name",
    "parse_offset_name",
]

#: Controllers constructible from a name alone: the two baselines and the ``reference``
#: supervisory rule (:mod:`vavlab.control.reference`).
BASELINES: dict[str, type[Controller]] = {
    "a2006": ASHRAE2006Controller,
    "g36": Guideline36Controller,
    "reference": ReferenceController,
}

#: The rules controller's one name; :data:`ALIASES` maps other accepted spellings to it.
RULES = "rules"

#: Accepted alternative names (``"re"``: the paper's "rule extraction" controller).
ALIASES = {"re": RULES}

#: Controllers that need a trained model file: name -> keyword of that file (``search``: the
#: tuned parameters of ``vavlab search``, :mod:`vavlab.control.search`).
LEARNED = {"drl": "model", RULES: "rules", "search": "params"}


def canonical_name(name: str) -> str:
    """The controller's one name for ``name`` (case and spaces ignored, aliases resolved).

    Raises
    ------
    ConfigError
        Unknown name (the message lists the known ones).
    """
    parsed = parse_offset_name(name)
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    if parsed is not None:
        return offset_name(*parsed)
    if key not in BASELINES and key not in LEARNED:
        known = ", ".join([*sorted(BASELINES), *LEARNED])
        raise ConfigError(
            f"unknown controller '{name}'. Fix: choose one of {known} "
            "(drl with model=PATH, rules with rules=PATH, search with params=PATH),"
            " or a2006/g36 with a fixed zone cooling-setpoint offset, e.g. g36+0.5K"
        )
    return key


def make_controller(name: str, **kwargs: Any) -> Controller:
    """Make a controller by name, passing ``kwargs`` to it.

    ``"a2006"``, ``"g36"`` and ``"reference"`` take their own keyword arguments; ``"drl"`` needs
    ``model=PATH`` (a SAC zip from ``vavlab train``) and accepts ``base=``, ``name=`` and
    ``allow_other_building=`` (:func:`vavlab.rl.policy.drl_controller`); ``"rules"`` (alias
    ``"re"``) needs ``rules=PATH`` or a :class:`~vavlab.extract.rules.RuleBook` and accepts
    ``base=``, ``name=`` and ``allow_other_building=`` (:func:`vavlab.extract.rules_controller`);
    ``"search"`` needs ``params=PATH`` (the ``search.json`` of ``vavlab search``) and accepts
    ``base=``, ``name=`` and ``control_step_s=`` (:class:`vavlab.control.search.SearchController`).
    ``"a2006"``, ``"g36"`` and ``"reference"`` also take ``zone_offset=`` [K] (or a name like
    ``"g36+0.5K"``): the occupied cooling setpoint is ``cooling_setpoint_occupied`` (24 °C) + the
    offset (the reference rule's: that of its A2006 base), the controller's name ``"g36+0.5K"``.

    Raises
    ------
    ConfigError
        Unknown name, ``drl`` / ``rules`` / ``search`` without their file, or a ``search.json``
        that is missing or malformed.
    """
    key = canonical_name(name)
    if "zone_offset" in kwargs and (parse_offset_name(key) or (key, 0.0))[0] not in OFFSET_BASELINES:
        raise ConfigError(
            f"controller '{name}' takes no zone_offset. Fix: use it with {', '.join(OFFSET_BASELINES)}"
            " (a learned offset: the 'extended' action set of training)"
        )
    if key == "drl":
        model = kwargs.pop("model", None)
        if model is None:
            raise ConfigError(
                "controller 'drl' needs a trained model. Fix: pass model=PATH "
                "(--model DIR/model.zip), e.g. from `vavlab train --out DIR`"
            )
        from vavlab.rl.policy import drl_controller  # torch is imported only when needed

        return drl_controller(model, **kwargs)
    if key == RULES:
        rules = kwargs.pop("rules", None)
        if rules is None:
            raise ConfigError(
                "controller 'rules' needs a rules file. Fix: pass rules=PATH "
                "(--rules DIR/rules.json), e.g. from `vavlab extract --out DIR`"
            )
        from vavlab.extract import rules_controller

        return rules_controller(rules, **kwargs)
    if key == "search":
        params = kwargs.pop("params", None)
        if params is None:
            raise ConfigError(
                "controller 'search' needs its tuned parameters. Fix: run `vavlab search --out DIR` "
                "first and pass params=DIR/search.json (--params DIR/search.json)"
            )
        return SearchController(params=params, **kwargs)
    parsed = parse_offset_name(key)
    offset = 0.0
    if parsed is not None:
        key, offset = parsed
    if "zone_offset" in kwargs:
        if parsed is not None:
            raise ConfigError(f"controller '{name}' already names its offset; do not pass zone_offset= as well")
        offset = check_zone_offset(kwargs.pop("zone_offset"))
    if offset == 0.0:
        return BASELINES[key](**kwargs)
    nominal = float(kwargs.pop("cooling_setpoint_occupied", 24.0))
    if key == "reference":
        if "base" in kwargs:
            raise ConfigError(f"controller '{name}' sets its base's setpoint itself; do not pass base= as well")
        ref = ReferenceController(base=ASHRAE2006Controller(cooling_setpoint_occupied=nominal + offset), **kwargs)
        ref.name = offset_name(key, offset)
        return ref
    cls: type[ASHRAE2006Controller] | type[Guideline36Controller] = (
        ASHRAE2006Controller if key == "a2006" else Guideline36Controller
    )
    ctrl = cls(cooling_setpoint_occupied=nominal + offset, **kwargs)
    ctrl.name = offset_name(key, offset)
    return ctrl


def deployment_teacher(from_dir: str | Path) -> HybridController | None:
    """The DRL policy of a deployment folder (or a `vavlab train` folder) as a teacher for rule refinement.

    The model is ``from_dir/model.zip`` or the model file the deployment's metadata names
    (:func:`vavlab.extract.pipeline.deployment_model`); None when there is none.
    """
    from vavlab.extract.pipeline import deployment_model

    model = deployment_model(from_dir)
    return make_controller("drl", model=model) if model is not None else None  # type: ignore[return-value]
