"""Deep-RL supervisory controller: SAC training with an A2006 imitation warm start, deployment."""

from vavlab.rl.checkpoints import latest_checkpoint
from vavlab.rl.config import TrainConfig
from vavlab.rl.imitation import ExpertEpisode, prefill_replay_buffer, record_expert_episode
from vavlab.rl.policy import DRLController, drl_controller, load_model
from vavlab.rl.spaces import rescaled, scale_action, unscale_action
from vavlab.rl.train import TrainResult, train

__all__ = [
    "DRLController",
    "ExpertEpisode",
    "TrainConfig",
    "TrainResult",
    "drl_controller",
    "latest_checkpoint",
    "load_model",
    "prefill_replay_buffer",
    "record_expert_episode",
    "rescaled",
    "scale_action",
    "train",
    "unscale_action",
]
