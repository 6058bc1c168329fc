"""vavlab: supervisory control of multi-zone VAV air handling units.

Layers (one sub-package each): ``building`` (EnergyPlus models), ``weather`` (EPW and
forecasts), ``energyplus`` (C-API binding and co-simulation), ``hvac`` (AHU/VAV plant
physics), ``control`` (sequences and the controller interface), ``env`` (closed-loop
simulation and the gymnasium environment), ``kpi``, ``extract`` (rule extraction) and
``report``.
"""

__version__ = "0.1.0"
