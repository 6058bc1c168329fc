"""vavlab.control: the controller interface, CDL-equivalent blocks and the two baselines.

- :class:`~vavlab.control.base.Controller` / :class:`~vavlab.control.base.ControlObservation`
- :class:`~vavlab.control.a2006.ASHRAE2006Controller` (``"a2006"``)
- :class:`~vavlab.control.g36.Guideline36Controller` (``"g36"``)
- :class:`~vavlab.control.schedule.StudySchedule`, :class:`~vavlab.control.swt.ChilledWaterReset`
"""

from vavlab.control.a2006 import A2006Mode, ASHRAE2006Controller
from vavlab.control.base import Controller, ControlObservation
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.g36_zone import G36Mode
from vavlab.control.schedule import StudySchedule
from vavlab.control.swt import ChilledWaterReset, chw_setpoint_curve

__all__ = [
    "A2006Mode",
    "ASHRAE2006Controller",
    "ChilledWaterReset",
    "ControlObservation",
    "Controller",
    "G36Mode",
    "Guideline36Controller",
    "StudySchedule",
    "chw_setpoint_curve",
]
