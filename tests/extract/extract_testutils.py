"""Test helpers: an analytic teacher policy and a synthetic decisions table."""

from __future__ import annotations

import numpy as np
import pandas as pd

ZONES = ("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN")


def names(zones=ZONES) -> list[str]:
    """Table 3 names (same order as vavlab.env.observation.observation_names)."""
    return (
        ["sat [°C]", "supply_air_flow [m3/s]", "outdoor_air_flow [m3/s]"]
        + [f"zat:{z} [°C]" for z in zones]
        + ["outdoor_drybulb [°C]"]
        + [f"vav_damper:{z} [-]" for z in zones]
        + [
            "fan_speed [-]",
            "mixed_air_temperature [°C]",
            "chw_flow [m3/s]",
            "swt [°C]",
            "rwt [°C]",
            "hour [h]",
            "occupancy [-]",
        ]
        + [f"outdoor_forecast_{h}h [°C]" for h in (1, 2, 3, 4)]
    )


def analytic_teacher(v: np.ndarray) -> np.ndarray:
    """Deterministic stand-in for the DRL policy: [SWT °C, damper -, valve -] from a Table 3 vector.

    SWT falls 0.3 K per K of the 2-h-ahead outdoor temperature above 22 °C and rises 1.5 K per K
    the mean zone temperature is below 23.5 °C; the economizer opens as the outdoor air gets
    colder than the zones (minus 1 K); the valve opens 0.2 per K of SAT above 13 °C.
    """
    v = np.asarray(v, dtype=float)
    sat, tz, tout, f2 = v[0], float(np.mean(v[3:8])), v[8], v[22]
    swt = np.clip(10.0 - 0.3 * (f2 - 22.0) + 1.5 * (23.5 - tz), 4.0, 15.0)
    damper = np.clip(0.2 + 0.8 * (tz - 1.0 - tout) / 4.0, 0.2, 1.0)
    valve = np.clip(0.5 + 0.2 * (sat - 13.0) + 0.3 * (tz - 24.0), 0.0, 1.0)
    return np.array([swt, damper, valve])


def synthetic_decisions(n_days: int = 12, seed: int = 1) -> pd.DataFrame:
    """A decisions table without simulation: 26 decisions a day, smooth daily weather, teacher labels."""
    rng = np.random.default_rng(seed)
    cols = names()
    rows = []
    for d in range(n_days):
        t_day = rng.uniform(22.0, 32.0)
        for k in range(26):
            hour = 6.0 + 0.5 * k
            tout = t_day - 6.0 * np.cos((hour - 4.0) / 24.0 * 2 * np.pi) + rng.normal(0, 0.3)
            zat = 23.5 + 0.15 * (tout - 26.0) + rng.normal(0, 0.5, 5)
            v = np.zeros(len(cols))
            v[0] = rng.uniform(11.0, 16.0)
            v[1] = rng.uniform(0.3, 1.0)
            v[2] = v[1] * rng.uniform(0.2, 1.0)
            v[3:8] = zat
            v[8] = tout
            v[9:14] = rng.uniform(0.2, 1.0, 5)
            v[14:19] = [
                rng.uniform(0.3, 1),
                rng.uniform(12, 18),
                rng.uniform(0, 2e-3),
                rng.uniform(5, 12),
                rng.uniform(10, 18),
            ]
            v[19], v[20] = hour, 0.9
            v[21:25] = tout + np.array([0.8, 1.5, 2.0, 2.2]) + rng.normal(0, 0.2, 4)
            v = v.astype(np.float32).astype(float)
            a = analytic_teacher(v)
            rows.append(
                {
                    "month": 7,
                    "day": 3 + d,
                    "hour": hour,
                    "day_of_week": 2,
                    "swt": a[0],
                    "damper": a[1],
                    "valve": a[2],
                    **dict(zip(cols, v)),
                }
            )
    return pd.DataFrame(rows)
