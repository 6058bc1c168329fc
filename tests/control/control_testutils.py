"""Test helper shared by the A2006 and G36 tests (imported as a module; no fixtures)."""

from __future__ import annotations


def run(ctrl, clock, make_obs, n, **obs_kw):
    """Run n steps; return (modes, commands, infos) per step."""
    modes, cmds, infos = [], [], []
    for _ in range(n):
        cmds.append(ctrl.predict(make_obs(hour=clock.hour, day_of_week=clock.dow, dt=clock.dt, **obs_kw)))
        infos.append(ctrl.info())
        modes.append(ctrl.mode)
        clock.advance()
    return modes, cmds, infos
