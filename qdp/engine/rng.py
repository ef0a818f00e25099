"""Per-seed random streams, drawn in chunks so the per-step loop makes one slice, not E calls.

Every (seed, purpose) pair has its own torch.Generator, seeded from a hash of both, so seed k's
numbers depend neither on which other seeds share the process nor on how often another purpose
was drawn. The Python loop over seeds runs once per `chunk` draws.
"""

from __future__ import annotations

import hashlib

import torch


def derive_seed(seed: int, purpose: str) -> int:
    """A 63-bit seed for one (seed, purpose) pair."""
    digest = hashlib.sha256(f"qdp/{seed}/{purpose}".encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1


def reset_seed(seed: int, episode: int) -> int:
    """Env reset seed of a training episode (so an episode can be replayed exactly)."""
    return derive_seed(seed, f"reset/{episode}") % 2**32


def generator(seed: int, purpose: str) -> torch.Generator:
    """A CPU generator for one (seed, purpose) pair."""
    return torch.Generator().manual_seed(derive_seed(seed, purpose))


class Stream:
    """Draws of `shape` per seed per call: ``next()`` -> (E, *shape), standard normal or uniform [0, 1)."""

    def __init__(self, seeds: tuple[int, ...], purpose: str, shape: tuple[int, ...], kind: str,
                 chunk: int, device: torch.device, dtype=torch.float32):
        assert kind in ("normal", "uniform")
        self.generators = [generator(s, purpose) for s in seeds]
        self.shape, self.kind, self.chunk, self.device, self.dtype = tuple(shape), kind, chunk, device, dtype
        self.buffer = torch.empty(0)
        self.pos = 0

    def _refill(self) -> None:
        draw = torch.randn if self.kind == "normal" else torch.rand
        per_seed = [draw((self.chunk, *self.shape), generator=g, dtype=self.dtype) for g in self.generators]
        self.buffer = torch.stack(per_seed, dim=1).to(self.device)  # (chunk, E, *shape)
        self.pos = 0

    def next(self) -> torch.Tensor:
        if self.pos >= self.buffer.shape[0]:
            self._refill()
        out = self.buffer[self.pos]
        self.pos += 1
        return out

    def state_dict(self) -> dict:
        return {"generators": [g.get_state() for g in self.generators], "buffer": self.buffer.cpu(), "pos": self.pos}

    def load_state_dict(self, state: dict) -> None:
        for g, s in zip(self.generators, state["generators"]):
            g.set_state(s)
        self.buffer, self.pos = state["buffer"].to(self.device), state["pos"]


class Streams(dict):
    """A run's named streams (name -> Stream), saved and loaded together."""

    def state_dict(self) -> dict:
        return {name: stream.state_dict() for name, stream in self.items()}

    def load_state_dict(self, state: dict) -> None:
        missing = sorted(set(self) - set(state))
        if missing:
            raise KeyError(f"checkpoint lacks random stream(s) {', '.join(missing)}")
        for name, stream in self.items():
            stream.load_state_dict(state[name])


def training_streams(seeds: tuple[int, ...], act_dim: int, batch_size: int, chunk: int, device) -> Streams:
    """The streams every training run draws from (an advisor adds its own): exploration noise, B's batch
    indices, target-policy smoothing noise, B_h's batch indices and the bernoulli rule's coin."""
    return Streams(
        explore=Stream(seeds, "explore", (act_dim,), "normal", chunk, device),
        batch=Stream(seeds, "batch", (batch_size,), "uniform", chunk, device, torch.float64),
        smoothing=Stream(seeds, "smoothing", (batch_size, act_dim), "normal", chunk, device),
        human_batch=Stream(seeds, "human_batch", (batch_size,), "uniform", chunk, device, torch.float64),
        ask=Stream(seeds, "ask", (), "uniform", chunk, device),
    )
