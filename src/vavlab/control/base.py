"""The one controller interface shared by every controller in vavlab.

Rule-based sequences (ASHRAE 2006, Guideline 36), the learned SAC policy and the extracted
rules all implement :class:`Controller`, so one evaluation loop
(:func:`vavlab.env.loop.evaluate`) serves them all. A controller is called once per HVAC step
with a :class:`ControlObservation` and returns :class:`~vavlab.hvac.types.PlantCommands`.
"""

from __future__ import annotations

from abc import abstractmethod

from vavlab.control.observation import ControlObservation
from vavlab.control.schedule import StudySchedule
from vavlab.hvac.plant import measured_sat  # noqa: F401  (re-exported: the controllers' SAT reading)
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantState  # noqa: F401  (PlantState re-exported)

__all__ = ["ControlObservation", "Controller", "PlantCommands", "PlantDesign", "PlantState", "measured_sat"]


class Controller:
    """Supervisory controller: observations in, plant commands out, once per HVAC step.

    A plain class, not an ``abc.ABC``: ``isinstance`` against an ABC goes through
    ``ABCMeta.__instancecheck__`` and its per-class caches, and a class compiled by mypyc (the
    A2006 and G36 controllers in the compiled build) gets no cache of its own: it shares its
    ABC parent's, so ``isinstance(a2006, Guideline36Controller)`` being False once made
    ``isinstance(a2006, Controller)`` False afterwards. Plain classes check the MRO. ``reset`` and
    ``predict`` are still marked abstract for type checkers; a subclass must define both.
    """

    #: Short name used in file names and tables (e.g. ``"a2006"``).
    name: str = "controller"

    #: The occupancy / HVAC-availability schedule the controller follows (frozen, so one
    #: default instance is shared); :func:`vavlab.env.run.simulate` gives this same object to
    #: the system, so the recorded ``occupied`` / ``operating`` flags and the observations
    #: follow it too.
    schedule: StudySchedule = StudySchedule()

    @abstractmethod
    def reset(self, design: PlantDesign, dt: float) -> None:
        """Prepare for a new run of the plant ``design`` at HVAC step ``dt`` [s]."""
        raise NotImplementedError(f"{type(self).__name__} does not define reset(design, dt)")

    @abstractmethod
    def predict(self, obs: ControlObservation) -> PlantCommands:
        """Return the commands for the HVAC step that starts at ``obs``."""
        raise NotImplementedError(f"{type(self).__name__} does not define predict(obs)")

    def info(self) -> dict[str, float]:
        """Internal signals worth logging for the last step (setpoints, modes...)."""
        return {}
