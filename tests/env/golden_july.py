"""Golden results: the July KPIs of the two baselines, pinned (tests/env/test_simulate_july.py).

Run: ``vavlab simulate --controller {a2006,g36} --out DIR`` with the defaults (generated DOE
small office, Chicago O'Hare TMY3, 1–31 July 2017, 60 s HVAC / 5 min zone steps, seed 0);
the values are ``DIR/kpis.json``. Measured at main 8f4ebde (16 Dec 2026), rounded; they equal
the README's results table.

How to update (only for an *intended* change of the simulation results):

1. rerun both commands above (or ``pytest -m slow tests/env/test_simulate_july.py -s``,
   which prints the new values),
2. replace the numbers below, all of them for both controllers, in one commit,
3. add a ``CHANGELOG.md`` entry under "Unreleased" naming the change and its effect on each
   KPI (old → new), and update the README's results table where it quotes them.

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
        "energy_fan_kWh": 88.9780,
        "energy_chiller_kWh": 1337.8594,
        "energy_total_kWh": 1426.8374,
        "zat_violation_degC": 0.0,
        "zat_violation_operating_degC": 4.8275,
        "tdis_Kh_per_zone": 0.03873,
    },
    "g36": {
        "energy_fan_kWh": 63.8990,
        "energy_chiller_kWh": 1285.8539,
        "energy_total_kWh": 1349.7529,
        "zat_violation_degC": 0.0,
        "zat_violation_operating_degC": 0.9197,
        "tdis_Kh_per_zone": 0.04178,
    },
}
