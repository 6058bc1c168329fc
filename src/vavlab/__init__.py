"""vavlab: supervisory control of multi-zone VAV air handling units.

Layers (one sub-package each): ``building`` (EnergyPlus models), ``weather`` (EPW and
forecasts), ``energyplus`` (C-API binding and co-simulation), ``hvac`` (AHU/VAV plant
physics), ``control`` (sequences and the controller interface), ``env`` (closed-loop
simulation and the gymnasium environment), ``kpi``, ``extract`` (rule extraction) and
``report``.

``import vavlab`` registers the gymnasium environment :data:`ENV_ID`
(``gymnasium.make("vavlab/AHUSupervisory-v0", spec=RunSpec(...))``, see the README). It
does so without importing gymnasium itself (about half a second): when gymnasium is
already imported the environment is registered at once, otherwise as soon as gymnasium's
import completes.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from collections.abc import Sequence
from types import ModuleType

__version__ = "0.1.0"

#: The gymnasium id of :class:`vavlab.env.gym_env.AHUSupervisoryEnv`.
ENV_ID = "vavlab/AHUSupervisory-v0"

#: The per-HVAC-step modules that the build compiles to C extensions with mypyc (``setup.py``,
#: ``docs/performance.md``). Without a C compiler at install time they run interpreted, with
#: the same results.
COMPILED_MODULES = (
    "vavlab.energyplus.state",
    "vavlab.hvac.types",
    "vavlab.control.observation",
    "vavlab.weather.interp",
    "vavlab.hvac.kernel",
    "vavlab.hvac.plant",
    "vavlab.control.blocks",
    "vavlab.control.weekly",
    "vavlab.control.memo",
    "vavlab.control.optimal_start",
    "vavlab.control.swt",
    "vavlab.control.g36_zone",
    "vavlab.control.a2006",
    "vavlab.control.g36",
    "vavlab.energyplus.episode",
    "vavlab.env.system",
    "vavlab.env.record",
)


def compiled_modules() -> tuple[str, ...]:
    """The modules of :data:`COMPILED_MODULES` that this installation runs compiled (imports them)."""
    import importlib

    out = []
    for name in COMPILED_MODULES:
        loader = getattr(importlib.import_module(name), "__loader__", None)
        if isinstance(loader, importlib.machinery.ExtensionFileLoader):
            out.append(name)
    return tuple(out)


def build_summary() -> str:
    """One line: how many of :data:`COMPILED_MODULES` run compiled in this installation."""
    n = len(compiled_modules())
    if n == len(COMPILED_MODULES):
        return f"compiled (mypyc): all {n} per-step modules"
    if n == 0:
        return (
            "pure Python (no compiled modules: built without a C compiler, "
            "with VAVLAB_PURE_PYTHON=1, or run from the source tree)"
        )
    return f"partly compiled: {n} of {len(COMPILED_MODULES)} per-step modules"


def register_envs() -> None:
    """Register :data:`ENV_ID` with gymnasium (imports gymnasium; nothing happens when registered)."""
    from gymnasium.envs.registration import register, registry

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="vavlab.env.gym_env:AHUSupervisoryEnv")


class _RegisterAfterGymnasium(importlib.abc.MetaPathFinder):
    """Finds nothing itself: wraps gymnasium's own loader so that :func:`register_envs` runs after it."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != "gymnasium":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)  # once: the real finders locate gymnasium
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        loader = spec.loader if spec is not None else None
        exec_module = getattr(loader, "exec_module", None)
        if spec is None or exec_module is None:
            return spec

        def exec_then_register(module: ModuleType) -> None:
            exec_module(module)
            register_envs()

        loader.exec_module = exec_then_register  # type: ignore[union-attr, method-assign]
        return spec


if "gymnasium" in sys.modules:
    register_envs()
elif not any(isinstance(f, _RegisterAfterGymnasium) for f in sys.meta_path):
    sys.meta_path.insert(0, _RegisterAfterGymnasium())
