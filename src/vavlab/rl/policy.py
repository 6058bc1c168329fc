"""Deployment of a trained SAC agent through the common controller interface.

:func:`drl_controller` wraps a stable-baselines3 SAC model zip in a
:class:`~vavlab.control.hybrid.HybridController`: every 30 min of HVAC operating time the
policy builds the Table 3 vector (:func:`vavlab.env.observation.observation_vector`), asks the
model for its deterministic action in [-1, 1] and maps it to the physical (SWT, OA damper,
valve) bounds of the training environment. Outside operating hours (and during EnergyPlus
warm-up) A2006 (G36 for a model of the ``"g36"`` action set) decides alone, exactly as in
:class:`~vavlab.env.gym_env.AHUSupervisoryEnv`,
so ``vavlab.env.run.simulate(controller=drl_controller(path))`` replays the environment's
deployment episode and writes the same files as the baselines (plus ``decisions.parquet``).

A model trained with residual actions (:mod:`vavlab.rl.residual`, the ``vavlab`` preset)
carries its prior and scales in its building record; its [-1, 1] output is then mapped by
:func:`~vavlab.rl.residual.residual_to_physical` (prior + bounded correction), exactly as the
training environment did.

The action set (:data:`vavlab.control.hybrid.ACTION_SETS`) is the model's: the one its
building record names (``"actions"``, :func:`vavlab.env.building_record.building_record`), so a
model of the ``"g36"`` set (3 offsets of Guideline 36's set points) deploys as the G36-based
supervisor (G36 runs the plant, the model adjusts its SAT, chilled-water and zone cooling
setpoints); a record without the name (a model of an earlier vavlab) is read by the action
count: 3 actions the paper's (SWT, OA damper, valve), 4 the extended set (and the zone
cooling-setpoint offset [K]). The decision log has one column per action.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import ControlObservation
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import (
    ACTION_SETS,
    HeldAction,
    HybridController,
    SupervisoryActionSpace,
    actions_of_length,
    check_actions,
)
from vavlab.env.building_record import match_building, read_model_record
from vavlab.env.observation import n_observations as observation_length
from vavlab.env.observation import observation_vector, variant_of_length, variant_of_names
from vavlab.errors import ConfigError, InputError, InputFileError, ModelCompatibilityError
from vavlab.hvac.types import PlantDesign
from vavlab.rl.residual import ResidualSpec, residual_to_physical
from vavlab.rl.spaces import unscale_action

#: Action counts a deployable model may have (the paper's 3, the extended 4).
N_ACTIONS = tuple(len(names) for names in ACTION_SETS.values())


def _policy_class_module(path: Path) -> str:
    """Module of the policy class recorded in an SB3 zip ('' when absent)."""
    with zipfile.ZipFile(path) as zf:
        if "data" not in zf.namelist():
            return ""
        data = json.loads(zf.read("data").decode("utf-8"))
    entry = data.get("policy_class", {})
    return str(entry.get("__module__", "")) if isinstance(entry, dict) else ""


def load_model(model_path: str | Path, *, n_observations: int | None = None):
    """Load a SAC model zip and check it fits the supervisory environment.

    Parameters
    ----------
    model_path : path
        ``model.zip`` written by :func:`vavlab.rl.train.train` (or ``SAC.save``).
    n_observations : int, optional
        Expected length of the observation vector (15 + 2 x zones; 25 for the small office).

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        Not a stable-baselines3 SAC zip, or observation/action shapes that do not fit.
    """
    from stable_baselines3 import SAC

    path = Path(model_path)
    if not path.is_file():
        raise InputFileError(
            f"DRL model file {path} does not exist. Fix: train one with `vavlab train --out DIR` and pass DIR/model.zip"
        )
    if not zipfile.is_zipfile(path):
        raise InputError(
            f"{path} is not a stable-baselines3 model zip (not a zip archive). "
            "Fix: pass the model.zip written by `vavlab train`"
        )
    module = _policy_class_module(path)
    if "stable_baselines3.sac" not in module:
        found = module or "no SB3 'data' entry"
        raise InputError(
            f"{path} is not a stable-baselines3 SAC model (policy class from '{found}'); "
            "expected a SAC zip with a stable_baselines3.sac policy"
        )
    try:
        model = SAC.load(path, device="cpu")
    except Exception as exc:  # SB3 raises many kinds on corrupt archives
        raise InputError(f"{path} could not be loaded as a SAC model: {exc}") from exc
    obs_shape = tuple(model.observation_space.shape or ())
    act_shape = tuple(model.action_space.shape or ())
    if len(act_shape) != 1 or act_shape[0] not in N_ACTIONS:
        raise ModelCompatibilityError(
            f"model {path} has action shape {act_shape}, expected (3,) (SWT, OA damper, cooling valve)"
            " or (4,) (and the zone cooling-setpoint offset)"
        )
    low, high = model.action_space.low, model.action_space.high  # type: ignore[attr-defined]  # a Box
    if not (np.allclose(low, -1.0) and np.allclose(high, 1.0)):
        raise ModelCompatibilityError(
            f"model {path} acts in [{low.tolist()}, {high.tolist()}]; expected the "
            "rescaled [-1, 1] action space used by vavlab training"
        )
    if len(obs_shape) != 1 or (n_observations is not None and obs_shape != (n_observations,)):
        expected = f"({n_observations},)" if n_observations is not None else "a 1-D vector"
        raise ModelCompatibilityError(
            f"model {path} has observation shape {obs_shape}, expected {expected} "
            "(Table 3 vector: 15 + 2 x number of zones; + 3 calendar and 3 heating features for the vavlab preset)"
        )
    return model


class DRLController(HybridController):
    """Hybrid controller whose supervisory actions come from a SAC model (see module doc).

    Parameters
    ----------
    model : stable_baselines3.SAC
        Trained on the rescaled environment (actions in [-1, 1]).
    base : ASHRAE2006Controller or Guideline36Controller, optional
        Low-level controller (default: A2006 defaults, as in the environment; G36 defaults for a
        model of the ``"g36"`` action set).
    control_step_s : float
        Decision interval [s].
    name : str
    """

    def __init__(
        self,
        model,
        base: ASHRAE2006Controller | Guideline36Controller | None = None,
        control_step_s: float = 1800.0,
        name: str = "drl",
        *,
        building: dict | None = None,
        allow_other_building: bool = False,
        source: str = "",
    ) -> None:
        shape = tuple(model.action_space.shape or ())
        n_act = int(shape[0]) if len(shape) == 1 else -1
        actions = model_actions(building, n_act, source)
        super().__init__(base=base, policy=self._act, control_step_s=control_step_s, name=name, actions=actions)
        self.model = model
        self.building = building
        self.allow_other_building = bool(allow_other_building)
        self.source = source
        self.actions: SupervisoryActionSpace | None = None
        self.action_low: np.ndarray | None = None
        self.action_high: np.ndarray | None = None
        self.observation_variant = "paper"
        #: Residual map of the model (None: the action is the [-1, 1] rescaled physical action).
        self.residual = ResidualSpec.from_dict(building["residual"]) if building and building.get("residual") else None

    def reset(self, design: PlantDesign, dt: float) -> None:
        what = f"DRL model {self.source}".rstrip()
        match_building(self.building, design, what=what, allow_other_building=self.allow_other_building)
        shape = tuple(self.model.observation_space.shape)
        # The observation variant (paper: Table 3; vavlab: + calendar and heating features;
        # portable: zone aggregates) is the one the model's record names, else the one of its
        # input length.
        n_obs = int(shape[0]) if len(shape) == 1 else -1
        names = self.building.get("observation") if self.building else None
        if isinstance(names, list) and len(names) == n_obs:
            try:  # names of no variant (e.g. an earlier vavlab's 'vavlab' observation): refused, saying why
                self.observation_variant = variant_of_names(design, [str(x) for x in names])
            except ModelCompatibilityError as exc:
                raise ModelCompatibilityError(f"{what}: {exc}") from None
        else:
            self._variant_of_shape(design, shape, n_obs)
        super().reset(design, dt)
        self.actions = SupervisoryActionSpace.for_design(design, actions=self.actions_set)
        self.action_low, self.action_high = self.actions.low, self.actions.high

    def _variant_of_shape(self, design: PlantDesign, shape: tuple, n_obs: int) -> None:
        try:
            self.observation_variant = variant_of_length(design, n_obs)
        except ValueError:
            sizes = f"{observation_length(design, 'paper')} or {observation_length(design, 'vavlab')}"
            raise ModelCompatibilityError(
                f"the DRL model expects observations of shape {shape}, this building "
                f"({design.n_zones} zones) gives ({sizes},). Fix: use a model trained "
                "on this building"
            ) from None

    @staticmethod
    def _act(ctrl: DRLController, obs: ControlObservation) -> HeldAction:
        vec = observation_vector(obs, ctrl.design, variant=ctrl.observation_variant, schedule=ctrl.base.schedule)
        ctrl.last_observation = vec
        scaled, _ = ctrl.model.predict(vec, deterministic=True)
        assert ctrl.actions is not None, "reset() first"
        a = np.asarray(scaled).reshape(-1)
        if ctrl.residual is not None:
            physical = residual_to_physical(
                a, vec, ctrl.design.n_zones, ctrl.actions, ctrl.residual, ctrl.base.schedule
            )
        else:
            physical = unscale_action(a, ctrl.actions.low, ctrl.actions.high)
        return ctrl.actions.from_array(physical)


def model_actions(building: dict | None, n_actions: int, source: str = "") -> str:
    """The action set of a model: the one its building record names, else the one of its
    ``n_actions`` (``"paper"`` or ``"extended"``, :func:`vavlab.control.hybrid.actions_of_length`).

    Raises
    ------
    ModelCompatibilityError
        The record names a set this version does not know, or one of another action count.
    """
    what = f"DRL model {source}".rstrip()
    recorded = building.get("actions") if building else None
    if recorded is None:
        return actions_of_length(n_actions)
    try:
        actions = check_actions(str(recorded))
    except ConfigError as exc:
        raise ModelCompatibilityError(f"{what}: its record names {exc}") from None
    if len(ACTION_SETS[actions]) != n_actions:
        raise ModelCompatibilityError(
            f"{what}: its record names the '{actions}' action set ({len(ACTION_SETS[actions])} actions: "
            f"{', '.join(ACTION_SETS[actions])}), the model has {n_actions} actions. Fix: use the model.zip "
            "`vavlab train` wrote, unchanged"
        )
    return actions


def drl_controller(
    model_path: str | Path,
    *,
    base: ASHRAE2006Controller | Guideline36Controller | None = None,
    name: str = "drl",
    allow_other_building: bool = False,
) -> HybridController:
    """A :class:`HybridController` driven by the SAC model at ``model_path``.

    Parameters
    ----------
    model_path : path
        SAC model zip (``DIR/model.zip`` of ``vavlab train``).
    base : ASHRAE2006Controller or Guideline36Controller, optional
        Low-level controller for fan and VAV boxes (default: A2006 defaults; G36 defaults for a
        model of the ``"g36"`` action set, which needs a Guideline36Controller).
    name : str
        Controller name in result files.
    allow_other_building : bool
        Deploy on a building whose zones differ from those the model was trained on
        (recorded in the zip, :mod:`vavlab.env.building_record`), mapping them by order
        (same count), with a warning; by default that is an error.

    Raises
    ------
    FileNotFoundError, ValueError
        See :func:`load_model`.
    OtherBuildingError
        At reset, on a building with other zones (see ``allow_other_building``).
    """
    model = load_model(model_path)
    return DRLController(
        model,
        base=base,
        name=name,
        building=read_model_record(model_path),
        allow_other_building=allow_other_building,
        source=str(model_path),
    )
