"""``isinstance`` against the controller classes gives the MRO's answer in any order.

In the compiled build the A2006 and G36 controllers are mypyc classes. With an ``abc.ABC``
controller base they shared its ``ABCMeta`` instance cache, so a negative check against one
subclass (``isinstance(a2006, Guideline36Controller)``, made by the G36-based supervisor) was
then returned for the base too: ``isinstance(a2006, Controller)`` became False and
``vavlab reproduce`` stopped at its reference stage ("needs a Controller object"). The checks
below run in both orders; the suite runs on the compiled install in CI.
"""

from __future__ import annotations

import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import Controller
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import HybridController
from vavlab.control.reference import ReferenceController


def test_negative_subclass_checks_do_not_leak_into_the_base():
    a, g = ASHRAE2006Controller(), Guideline36Controller()
    for _ in range(2):  # the second round reads whatever the first one cached
        assert not isinstance(a, Guideline36Controller) and not isinstance(g, ASHRAE2006Controller)
        assert isinstance(a, Controller) and isinstance(g, Controller)
        assert isinstance(a, ASHRAE2006Controller) and isinstance(g, Guideline36Controller)


def test_the_g36_supervisor_then_the_reference_rule():
    # the order of `vavlab reproduce`'s stages: the G36-based supervisor checks its base first
    HybridController(actions="g36")
    with pytest.raises(Exception, match="supervises a Guideline36Controller"):
        HybridController(ASHRAE2006Controller(), actions="g36")
    ref = ReferenceController()
    assert isinstance(ref, Controller) and isinstance(ref.base, ASHRAE2006Controller)
    assert not isinstance(ref.base, Guideline36Controller)
