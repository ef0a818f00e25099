"""Per-seed replay buffers as preallocated tensors.

B (ReplayBuffer) receives one transition per seed per step, so all seeds share one write pointer.
B_h (AdviceBuffer) receives a pair only for the seeds that were advised; it writes every step into
a scratch slot and advances each seed's pointer by its advice flag, so adding needs no host sync.
Both sample by one `index_select` per field over the seeds' rows laid end to end (the same rows as indexing
`t[seed, idx]`, several times faster on CPU: docs/performance.md).
"""

from __future__ import annotations

import torch


def gather_rows(t: torch.Tensor, flat: torch.Tensor) -> torch.Tensor:
    """t (E, slots, ...) at flat row indices (E, batch) into t.flatten(0, 1) -> (E, batch, ...): t[k, idx[k, b]]."""
    return t.flatten(0, 1).index_select(0, flat.reshape(-1)).view(*flat.shape, *t.shape[2:])


class ReplayBuffer:
    """B: transitions (s, a, r, s', terminated) per seed, ring of `capacity` slots.

    Tensors: obs, next_obs (E, capacity, obs_dim); act (E, capacity, act_dim); rew, term (E, capacity).
    """

    def __init__(self, seeds: int, capacity: int, obs_dim: int, act_dim: int, device: torch.device):
        self.capacity = capacity
        self.obs = torch.zeros(seeds, capacity, obs_dim, device=device)
        self.next_obs = torch.zeros(seeds, capacity, obs_dim, device=device)
        self.act = torch.zeros(seeds, capacity, act_dim, device=device)
        self.rew = torch.zeros(seeds, capacity, device=device)
        self.term = torch.zeros(seeds, capacity, device=device)
        self.ptr = 0
        self.size = 0
        self._offsets = (torch.arange(seeds, device=device) * capacity).unsqueeze(1)  # seed k's first flat row

    def add(self, obs, act, rew, next_obs, term) -> None:
        """One transition per seed: obs (E, obs_dim), act (E, act_dim), rew and term (E,)."""
        i = self.ptr
        self.obs[:, i] = obs
        self.act[:, i] = act
        self.rew[:, i] = rew
        self.next_obs[:, i] = next_obs
        self.term[:, i] = term
        self.ptr = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, uniform: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """Batch from uniform draws (E, batch) in [0, 1): (obs, act, rew, next_obs, term), each (E, batch, ...)."""
        flat = (uniform * self.size).long().clamp_(max=self.size - 1) + self._offsets
        return tuple(gather_rows(t, flat) for t in (self.obs, self.act, self.rew, self.next_obs, self.term))

    FIELDS = ("obs", "next_obs", "act", "rew", "term")

    def state_dict(self) -> dict:
        """The filled part of every tensor (a checkpoint of an early run stays small) and the pointers."""
        size = self.size
        return {k: getattr(self, k)[:, :size].clone() for k in self.FIELDS} | {"ptr": self.ptr, "size": size}

    def load_state_dict(self, state: dict) -> None:
        size = state["size"]
        for k in self.FIELDS:
            getattr(self, k)[:, :size] = state[k]
        self.ptr, self.size = state["ptr"], size

    def bytes_per_transition(self) -> int:
        """Bytes one stored transition of one seed occupies."""
        return sum(t[0, 0].numel() * t.element_size() for t in (self.obs, self.next_obs, self.act, self.rew, self.term))


class AdviceBuffer:
    """B_h: advised pairs (s, a_h) per seed, each seed with its own size.

    Ring of capacity + 1 slots; slot ``ptr[k]`` is always scratch, the valid pairs are the
    ``size[k]`` slots before it. obs (E, capacity + 1, obs_dim), act (E, capacity + 1, act_dim).
    """

    def __init__(self, seeds: int, capacity: int, obs_dim: int, act_dim: int, device: torch.device):
        self.slots = capacity + 1
        self.capacity = capacity
        self.obs = torch.zeros(seeds, self.slots, obs_dim, device=device)
        self.act = torch.zeros(seeds, self.slots, act_dim, device=device)
        self.ptr = torch.zeros(seeds, dtype=torch.long, device=device)
        self.size = torch.zeros(seeds, dtype=torch.long, device=device)
        self._rows = torch.arange(seeds, device=device)
        self._offsets = (self._rows * self.slots).unsqueeze(1)  # seed k's first flat row

    def add(self, obs: torch.Tensor, act: torch.Tensor, keep: torch.Tensor) -> None:
        """Write (obs, act) for every seed; keep (E,) bool says which seeds' pairs count."""
        self.obs[self._rows, self.ptr] = obs
        self.act[self._rows, self.ptr] = act
        step = keep.long()
        self.ptr = (self.ptr + step) % self.slots
        self.size = torch.clamp(self.size + step, max=self.capacity)

    FIELDS = ("obs", "act", "ptr", "size")

    def state_dict(self) -> dict:
        return {k: getattr(self, k).clone() for k in self.FIELDS}

    def load_state_dict(self, state: dict) -> None:
        for k in self.FIELDS:
            setattr(self, k, state[k])

    def sample(self, uniform: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(obs, act) of shapes (E, batch, ...) from uniform draws (E, batch); seeds with size 0 get slot garbage."""
        back = (uniform * self.size.unsqueeze(1)).long() + 1
        flat = (self.ptr.unsqueeze(1) - back) % self.slots + self._offsets
        return gather_rows(self.obs, flat), gather_rows(self.act, flat)
