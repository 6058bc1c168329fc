"""Closed-loop simulation (building + plant), the evaluation loop and the gymnasium environment."""

from gymnasium.envs.registration import register, registry

ENV_ID = "vavlab/AHUSupervisory-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="vavlab.env.gym_env:AHUSupervisoryEnv")

__all__ = ["ENV_ID"]
