"""A training run's checkpoint file: everything needed to continue it as if it had never stopped.

The file holds the config, the step, the current observations and ``parts``: each state owner's own
``state_dict()`` by name (the learner, B, the random streams, the advice path with B_h, the episode
book, the logs' byte lengths). This module knows the file and its format versions; which parts a run
has is the run's business (qdp.engine.train). Resuming truncates the logs to the recorded lengths and
brings every env back by resetting it with the episode's seed and replaying the episode's actions from B
(qdp.engine.envs, which checks the observation), so a resumed run writes the same episodes.csv as an
uninterrupted one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
from dataclasses import fields
from pathlib import Path

import numpy as np
import torch

from qdp.config import RunConfig, to_dict, upgrade
from qdp.engine.advice.advisors import legacy_stream_names
from qdp.engine.episodes import FIELDS as EPISODE_FIELDS
from qdp.errors import ConfigError
from qdp.files import write_bytes
from qdp.overrides import field_types

FORMAT = 2
"""1: the Trainer's attributes by name (before 2026-12-14; converted on load); 2: parts by name."""


DIGEST = b"qdp-checkpoint sha256 "
"""The file's first bytes since 2026-12-17: DIGEST, the SHA-256 (hex) of the torch.save payload, a newline, the
payload. A file without them (older code) is read as a plain torch.save file."""


def save(path: Path, config: RunConfig, step: int, wall_offset: float, obs: np.ndarray, parts: dict) -> None:
    """Write a checkpoint atomically (temp file + rename) with the digest of its payload; parts: name -> object
    with state_dict()."""
    state = {"format": FORMAT, "config": to_dict(config), "step": step, "wall_offset": wall_offset,
             "obs": obs.copy(), "parts": {name: part.state_dict() for name, part in parts.items()}}
    write_state(path, state)


def write_state(path: Path, state: dict) -> None:
    """Write a checkpoint's state dict (today's format) atomically, its digest first."""
    buffer = io.BytesIO()
    torch.save(state, buffer)
    payload = buffer.getvalue()
    write_bytes(path, DIGEST + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload)


def _payload(path: Path) -> io.BytesIO | Path:
    """The torch.save payload of a checkpoint file, its digest checked (a ConfigError names a damaged file)."""
    with open(path, "rb") as f:
        head = f.read(len(DIGEST))
        if head != DIGEST:
            return Path(path)  # written before checkpoints had a digest
        recorded = f.read(65)[:64].decode("ascii", "replace")
        payload = f.read()
    if hashlib.sha256(payload).hexdigest() != recorded:
        raise ConfigError(f"checkpoint {path} is damaged (its bytes no longer match the SHA-256 it was written with); "
                          f"delete {Path(path).parent} to start over")
    return io.BytesIO(payload)


def read_raw(path: Path) -> dict:
    """The checkpoint at `path` as written (today's format only, on the CPU), without comparing it to a config; an
    unreadable or older file is a ConfigError naming it."""
    try:
        state = torch.load(_payload(path), map_location="cpu", weights_only=False)
    except ConfigError:
        raise
    except Exception as err:
        raise ConfigError(f"checkpoint {path} is unreadable ({type(err).__name__}); delete it to start over") from None
    if state.get("format", 1) != FORMAT:
        raise ConfigError(f"checkpoint {path} has format {state.get('format', 1)}; only format {FORMAT} (today's) is "
                          "read here: resume it once with this code, which rewrites it at its next checkpoint")
    return state


def read(path: Path, config: RunConfig, device: torch.device) -> dict:
    """The checkpoint at `path` in today's format; an unreadable file, another config or an unknown format is
    a ConfigError naming what to do."""
    try:
        state = torch.load(_payload(path), map_location=device, weights_only=False)
    except ConfigError:
        raise
    except Exception as err:
        raise ConfigError(f"checkpoint {path} is unreadable ({type(err).__name__}); delete it to start over") from None
    diff = config_differences(state["config"], to_dict(config))
    if diff:
        raise ConfigError(f"checkpoint {path} belongs to a run with a different config (differs in: "
                          f"{', '.join(diff)}); use another --out or delete {Path(path).parent}")
    version = state.get("format", 1)
    if version == 1:
        return from_format_1(state, config)
    if version != FORMAT:
        raise ConfigError(f"checkpoint {path} has format {version}, this code reads 1 and {FORMAT}; "
                          f"resume it with the code that wrote it, or delete {Path(path).parent} to start over")
    return state


def from_format_1(state: dict, config: RunConfig) -> dict:
    """A checkpoint written by the code before the run's state had owners, in today's layout."""
    host, names = state["host"], legacy_stream_names(config.advice)
    advice = {"queue": state["queue"], "counters": state["counters"], "human": state["human"],
              "r_episode": host["r_episode"], "advice_total": host["advice_total"],
              "queries_total": host["queries_total"]}
    parts = {"learner": state["learner"], "buffer": state["buffer"],
             "streams": {names.get(k, k): v for k, v in state["streams"].items()}, "advice": advice,
             "episodes": {k: host[k] for k in EPISODE_FIELDS}, "logs": state["logs"]}
    return {"format": FORMAT, "config": state["config"], "step": state["step"], "wall_offset": state["wall_offset"],
            "obs": state["obs"], "parts": parts}


def execution_keys(cls=RunConfig, prefix: str = "") -> frozenset[str]:
    """The dotted keys whose fields carry the EXECUTION metadata."""
    out = set()
    for f in fields(cls):
        tp = field_types(cls)[f.name]
        if dataclasses.is_dataclass(tp):
            out |= execution_keys(tp, f"{prefix}{f.name}.")
        elif f.metadata.get("execution"):
            out.add(prefix + f.name)
    return frozenset(out)


def config_differences(saved: dict, ours: dict) -> list[str]:
    """Dotted keys whose values differ between two `to_dict` configs, leaving out the execution keys; a key renamed
    since `saved` was written is compared under today's name (qdp.config.upgrade).

    A key missing from `saved` (a field added since it was written) counts as different unless ours holds its
    default (the code before the field computed what the default computes) or it is an execution key.
    """
    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            out |= flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
        return out

    a, b, skip = flat(upgrade(saved)), flat(upgrade(ours)), execution_keys()
    defaults = flat(to_dict(RunConfig()))
    missing = object()
    return sorted(k for k in a.keys() | b.keys()
                  if k not in skip and a.get(k, missing) != b.get(k, missing)
                  and not (k not in a and k in defaults and b.get(k, missing) == defaults[k]))
