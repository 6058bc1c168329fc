"""The Python entry point: ``vavlab.run(controller, spec)`` runs one closed loop in memory.

``import vavlab`` makes :func:`run` reachable as ``vavlab.run`` without importing it (a lazy
module attribute). It names controllers as the command line does (through
:func:`vavlab.controllers.make_controller`) and writes nothing: the :class:`~vavlab.env.run.Result`
holds the time series, KPIs, plant design and metadata, and ``result.save(DIR)`` writes the
files of ``vavlab simulate --out DIR``.
"""

from __future__ import annotations

from typing import Any

from vavlab.control.base import Controller
from vavlab.controllers import make_controller
from vavlab.env.run import Result, run_closed_loop
from vavlab.errors import ConfigError, InputTypeError
from vavlab.spec import RunSpec

__all__ = ["Result", "RunSpec", "run"]


def run(controller: str | Controller, spec: RunSpec | None = None, *, progress: bool = False, **options: Any) -> Result:
    """Run one controller in closed loop over ``spec``'s period, in memory.

    EnergyPlus works in a temporary folder, removed at the end; nothing else is written until
    :meth:`Result.save <vavlab.env.run.Result.save>`.

    Parameters
    ----------
    controller : str or Controller
        A name as ``vavlab simulate --controller`` takes it (``"a2006"``, ``"g36"``,
        ``"reference"``, ``"g36+0.5K"``, ``"drl"``, ``"rules"``, ``"search"``), or a
        :class:`~vavlab.control.base.Controller` object.
    spec : RunSpec, optional
        Period, weather, building, steps, forecast error, seed and sizing (default:
        ``RunSpec()``, the defaults of ``vavlab simulate``: July in Chicago, the generated
        small office).
    progress : bool
        Show a progress bar.
    **options
        The controller's keyword arguments for :func:`~vavlab.controllers.make_controller`
        (``model=PATH`` for ``"drl"``, ``rules=PATH`` for ``"rules"``, ``params=PATH`` for
        ``"search"``, ``zone_offset=`` ...); recorded in ``metadata["inputs"]["controller_inputs"]``.
        Only with a name.

    Returns
    -------
    Result
        ``timeseries``, ``kpis`` (what ``kpis.json`` holds), ``design``, ``metadata`` and
        ``save(dir)``.

    Raises
    ------
    InputTypeError
        ``controller`` is neither a name nor a Controller, or ``spec`` is not a RunSpec.
    ConfigError
        An unknown controller name, options given with a Controller object, or settings the
        run cannot use (dates outside the weather file ...).
    """
    if spec is not None and not isinstance(spec, RunSpec):
        raise InputTypeError(
            f"spec must be a vavlab.spec.RunSpec, got {type(spec).__name__} {spec!r}. "
            'Fix: e.g. RunSpec(start="07-03", end="07-03")'
        )
    spec = RunSpec() if spec is None else spec
    if isinstance(controller, Controller):
        if options:
            raise ConfigError(
                f"options {sorted(options)} are the keyword arguments of a controller made by name, "
                f"but a Controller object ({controller.name}) was given. Fix: pass the name instead "
                "(e.g. run('drl', model=PATH)), or make the object with these arguments yourself"
            )
        return run_closed_loop(controller, spec, progress=progress)
    if not isinstance(controller, str):
        raise InputTypeError(
            f"controller must be a name or a Controller, got {type(controller).__name__} {controller!r}. "
            'Fix: e.g. vavlab.run("g36") or vavlab.run(make_controller("g36"))'
        )
    ctrl = make_controller(controller, **options)
    return run_closed_loop(ctrl, spec, controller_inputs=options, progress=progress)
