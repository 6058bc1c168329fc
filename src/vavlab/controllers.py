"""The composition root: controller names become controller objects here, and only here.

The command line and the study name controllers by text (``"a2006"``, ``"g36"``,
``"reference"``, ``"search"``, ``"drl"``, ``"rules"``); every library function below this module takes a
:class:`~vavlab.control.base.Controller` object. This module sits above ``rl`` and
``extract`` (it builds their controllers) and below ``study`` and ``cli``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import Controller
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import HybridController
from vavlab.control.reference import ReferenceController
from vavlab.control.search import SearchController
from vavlab.errors import ConfigError

#: Controllers constructible from a name alone: the two baselines and the ``reference``
#: supervisory rule (:mod:`vavlab.control.reference`, issue 14).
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
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    if key not in BASELINES and key not in LEARNED:
        known = ", ".join([*sorted(BASELINES), *LEARNED])
        raise ConfigError(
            f"unknown controller '{name}'. Fix: choose one of {known} "
            "(drl with model=PATH, rules with rules=PATH, search with params=PATH)"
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

    Raises
    ------
    ConfigError
        Unknown name, ``drl`` / ``rules`` / ``search`` without their file, or a ``search.json``
        that is missing or malformed.
    """
    key = canonical_name(name)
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
    return BASELINES[key](**kwargs)


def deployment_teacher(from_dir: str | Path) -> HybridController | None:
    """The DRL policy of a deployment folder (or a `vavlab train` folder) as a teacher for rule refinement.

    The model is ``from_dir/model.zip`` or the model file the deployment's metadata names
    (:func:`vavlab.extract.pipeline.deployment_model`); None when there is none.
    """
    from vavlab.extract.pipeline import deployment_model

    model = deployment_model(from_dir)
    return make_controller("drl", model=model) if model is not None else None  # type: ignore[return-value]
