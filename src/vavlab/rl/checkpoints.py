"""Checkpoints of SAC training: atomic write, the latest complete one, RNG states.

A checkpoint ``checkpoints/ep_NNN/`` holds the model zip, the replay buffer and
``state.json`` (episodes done, the Python/NumPy/torch RNG states, the episode rows);
``checkpoints/latest.json`` names the last complete one. Only the newest keeps its (large)
replay buffer. Used by :func:`vavlab.rl.train.train` to resume.
"""

from __future__ import annotations

import base64
import json
import os
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from vavlab.io.results import write_json_atomic


def rng_state() -> dict[str, Any]:
    """The Python, NumPy and torch global RNG states, JSON-able."""
    import torch

    np_state: Any = np.random.get_state()  # the legacy tuple form (legacy=True)
    py_state = random.getstate()
    return {
        "numpy": [np_state[0], np_state[1].tolist(), int(np_state[2]), int(np_state[3]), float(np_state[4])],
        "python": [py_state[0], list(py_state[1]), py_state[2]],
        "torch": base64.b64encode(torch.get_rng_state().numpy().tobytes()).decode("ascii"),
    }


def set_rng_state(state: dict[str, Any]) -> None:
    """Restore the states of :func:`rng_state`."""
    import torch

    n = state["numpy"]
    np.random.set_state((n[0], np.array(n[1], dtype=np.uint32), n[2], n[3], n[4]))
    p = state["python"]
    random.setstate((p[0], tuple(p[1]), p[2]))
    raw = np.frombuffer(base64.b64decode(state["torch"]), dtype=np.uint8).copy()
    torch.set_rng_state(torch.from_numpy(raw))


def write_checkpoint(ck_root: Path, model, state: dict[str, Any], record: dict[str, Any] | None = None) -> Path:
    """Write checkpoint ``ep_NNN`` atomically (temp folder, then rename) and point latest.json to it.

    ``record``: the building record (:mod:`vavlab.env.building_record`) written into the
    checkpoint's model zip, so a checkpoint deploys like the final model (for a residual
    policy the record carries its prior: without it the actions would be read as plain ones).
    """
    name = f"ep_{state['episodes_done']:03d}"
    final = ck_root / name
    tmp = ck_root / f".{name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    if record is not None:
        from vavlab.env.building_record import write_model_record

        write_model_record(tmp / "model.zip", record)
    model.save_replay_buffer(tmp / "replay_buffer.pkl")
    write_json_atomic(tmp / "state.json", state)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    write_json_atomic(ck_root / "latest.json", {"checkpoint": name, "episodes_done": state["episodes_done"]})
    for old in ck_root.glob("ep_*"):  # only the newest keeps its (large) replay buffer
        if old != final and (old / "replay_buffer.pkl").exists():
            (old / "replay_buffer.pkl").unlink()
    return final


def latest_checkpoint(ck_root: str | Path) -> tuple[Path, dict[str, Any]] | None:
    """(folder, state) of the last complete checkpoint under ``ck_root``, or None."""
    root = Path(ck_root)
    pointer = root / "latest.json"
    if not pointer.is_file():
        return None
    folder = root / json.loads(pointer.read_text())["checkpoint"]
    needed = [folder / n for n in ("model.zip", "replay_buffer.pkl", "state.json")]
    if not all(p.is_file() for p in needed):
        return None
    return folder, json.loads((folder / "state.json").read_text())
