"""The reference study's published numbers (facts to compare with, not results of vavlab).

Source: the paper in ``docs`` / project spec — Table 4 (decision-tree accuracy, §4.2),
Table 5 (total electric energy and ZAT violations per controller, §4.3) and Table 6 (fan
and chiller energy, §4.3); Turin, Italy, 1–31 July, Spawn of EnergyPlus (EnergyPlus envelope
and loads, Modelica HVAC), SAC trained for 20 episodes.
"""

from __future__ import annotations

#: Citation used in the report next to every paper value.
CITATION = (
    "paper Tables 4–6 (Turin, 1–31 July, Spawn of EnergyPlus; "
    "DRL: SAC, 20 episodes; RE: rules extracted from the DRL deployment)"
)

#: Controllers of the paper, in its table order.
PAPER_CONTROLLERS = ("a2006", "g36", "drl", "rules")

#: Table 5 / Table 6 [kWh] and ZAT violations [°C] per controller.
PAPER_KPIS: dict[str, dict[str, float]] = {
    "a2006": {
        "energy_total_kWh": 1179.0,
        "energy_fan_kWh": 213.0,
        "energy_chiller_kWh": 966.0,
        "zat_violation_degC": 9.9,
    },
    "g36": {
        "energy_total_kWh": 1146.0,
        "energy_fan_kWh": 179.0,
        "energy_chiller_kWh": 967.0,
        "zat_violation_degC": 14.8,
    },
    "drl": {"energy_total_kWh": 938.0, "energy_fan_kWh": 71.0, "energy_chiller_kWh": 867.0, "zat_violation_degC": 0.6},
    "rules": {
        "energy_total_kWh": 967.0,
        "energy_fan_kWh": 73.0,
        "energy_chiller_kWh": 894.0,
        "zat_violation_degC": 4.1,
    },
}

#: Table 4: accuracy of the three trees on the DRL deployment data (SWT in °C, the others in [-]).
PAPER_TREE_METRICS: dict[str, dict[str, float]] = {
    "swt": {"mae": 0.748, "mse": 1.132, "rmse": 1.064},
    "damper": {"mae": 0.024, "mse": 0.004, "rmse": 0.068},
    "valve": {"mae": 0.056, "mse": 0.022, "rmse": 0.149},
}

#: §4.2: number of rules (leaves) per tree, and the SWT tree's depth.
PAPER_RULE_COUNTS = {"swt": 7, "damper": 6, "valve": 9}
PAPER_SWT_TREE_DEPTH = 4

#: §4.1: training wall time (20 episodes) and deployment episode on an Intel i9 workstation [s].
PAPER_TRAINING_S = 3 * 3600.0
PAPER_DEPLOYMENT_S = 10 * 60.0

#: Floor area of the DOE small office [m²] (Table 1), for the paper's kWh/m².
PAPER_FLOOR_AREA_M2 = 511.16
