"""Closed-loop simulation (building + plant), the evaluation loop and the gymnasium environment."""

import vavlab

ENV_ID = vavlab.ENV_ID
vavlab.register_envs()

__all__ = ["ENV_ID"]
