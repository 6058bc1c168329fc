"""Golden results: the July KPIs of the two baselines, pinned (tests/env/test_simulate_july.py).

Run: ``vavlab simulate --controller {a2006,g36} --out DIR`` with the defaults (generated DOE
small office, Chicago O'Hare TMY3, 1–31 July 2017, 60 s HVAC / 5 min zone steps, seed 0);
the values are ``DIR/kpis.json``. Re-pinned for results version 2 (the Carrier 30RB100 chiller
clamped to its data, minimum outdoor air by feed-forward at the 62.1 requirement, the
economizer high limit of the climate zone; CHANGELOG.md "Unreleased"), 23 Dec 2026; before:
A2006 1475.7855, G36 1396.0032 kWh; first pinned at 8f4ebde (A2006 1426.8374, G36 1349.7529).

How to update (only for an *intended* change of the simulation results):

1. rerun both commands above (or ``pytest -m slow tests/env/test_simulate_july.py -s``,
   which prints the new values),
2. replace the numbers below, all of them for both controllers, in one commit,
3. add a ``CHANGELOG.md`` entry under "Unreleased" naming the change and its effect on each
   KPI (old → new), and update docs/results.md where it quotes them.

A failing golden test without such a change is a regression: find it, do not re-pin.
"""

from __future__ import annotations

#: Relative tolerance of every pinned KPI (0.1 %).
REL_TOL = 1e-3
#: Absolute floor for KPIs that are (near) zero, in their own unit ([°C·h], [K·h/zone]).
ABS_TOL = {"zat_violation_degC": 0.01, "zat_violation_operating_degC": 0.01, "tdis_Kh_per_zone": 1e-3}

#: July KPIs (kpis.json keys) per controller: energies [kWh], violations [°C·h] (occupied
#: 08–19 h; operating 06–19 h), BOPTEST tdis [K·h per zone].
JULY_KPIS: dict[str, dict[str, float]] = {
    "a2006": {
        "energy_fan_kWh": 127.5040,
        "energy_chiller_kWh": 1502.7727,
        "energy_total_kWh": 1630.2767,
        "zat_violation_degC": 0.0,
        "zat_violation_operating_degC": 5.2012,
        "tdis_Kh_per_zone": 0.04047,
    },
    "g36": {
        "energy_fan_kWh": 100.2480,
        "energy_chiller_kWh": 1472.7090,
        "energy_total_kWh": 1572.9570,
        "zat_violation_degC": 0.0,
        "zat_violation_operating_degC": 0.9515,
        "tdis_Kh_per_zone": 0.00113,
    },
}
