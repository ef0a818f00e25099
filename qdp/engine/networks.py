"""MLPs whose parameters carry a leading group dimension: one group per seed (and per critic).

A group's forward pass is one batched matmul (``torch.baddbmm``) for all groups at once, so E
seeds cost one kernel per layer, not E. Each group is initialised from its own generator, as
``nn.Linear`` would (U(-1/sqrt(fan_in), 1/sqrt(fan_in))), so seed k's networks do not depend on
which other seeds share the process.
"""

from __future__ import annotations

import math

import torch
from torch import nn


def _linear_init(gen: torch.Generator, fan_in: int, fan_out: int) -> tuple[torch.Tensor, torch.Tensor]:
    bound = 1.0 / math.sqrt(fan_in)
    weight = (torch.rand(fan_in, fan_out, generator=gen) * 2 - 1) * bound
    bias = (torch.rand(1, fan_out, generator=gen) * 2 - 1) * bound
    return weight, bias


class GroupMLP(nn.Module):
    """`groups` independent ReLU MLPs with layer sizes `sizes`.

    Parameters: ``weight_i`` (groups, in, out), ``bias_i`` (groups, 1, out).
    `generators` has one torch.Generator per group, consumed in group order.
    """

    def __init__(self, sizes: list[int], generators: list[torch.Generator], tanh_output: bool = False,
                 hidden_dtype: torch.dtype = torch.float32):
        super().__init__()
        self.sizes = list(sizes)
        self.hidden_dtype = hidden_dtype
        self.groups = len(generators)
        self.tanh_output = tanh_output
        weights, biases = [], []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            pairs = [_linear_init(g, fan_in, fan_out) for g in generators]
            weights.append(nn.Parameter(torch.stack([w for w, _ in pairs])))
            biases.append(nn.Parameter(torch.stack([b for _, b in pairs])))
        self.weights = nn.ParameterList(weights)
        self.biases = nn.ParameterList(biases)

    def parameter_list(self) -> list[torch.Tensor]:
        """Weights and biases interleaved, the order `forward_with` takes."""
        out = []
        for w, b in zip(self.weights, self.biases):
            out += [w, b]
        return out

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x: (groups, batch, in) -> (groups, batch, out)."""
        return self.forward_with(self.parameter_list(), x)

    def forward_with(self, params: list[torch.Tensor], x: torch.Tensor) -> torch.Tensor:
        """Forward with explicit parameters (e.g. detached ones, or one group's slice)."""
        layers = len(params) // 2
        for i in range(layers):
            weight, bias = params[2 * i], params[2 * i + 1]
            if 0 < i < layers - 1 and self.hidden_dtype != torch.float32:
                # hidden x hidden products in low precision (fp32 accumulation on AMX); the input and
                # output layers stay float32 so observations and Q values are never rounded
                low = self.hidden_dtype
                x = torch.baddbmm(bias.to(low), x.to(low), weight.to(low)).float()
            elif torch.compiler.is_compiling():
                # the same sums in float32 (bmm + bias == baddbmm); in the compiled update the add fuses into
                # the next elementwise kernel, where baddbmm first copies the broadcast bias into its output
                x = torch.bmm(x, weight) + bias
            else:
                x = torch.baddbmm(bias, x, weight)
            if i < layers - 1:
                x = torch.relu(x)
        return torch.tanh(x) if self.tanh_output else x


class Actor(GroupMLP):
    """Deterministic policy per seed: obs (E, B, obs_dim) -> action in [-1, 1] (E, B, act_dim)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, generators: list[torch.Generator],
                 hidden_dtype: torch.dtype = torch.float32):
        super().__init__([obs_dim, hidden, hidden, act_dim], generators, tanh_output=True, hidden_dtype=hidden_dtype)


class TwinCritic(GroupMLP):
    """Twin Q networks per seed, stored as 2E groups (seed k: groups 2k and 2k+1).

    ``q(obs, act)`` with obs (E, B, obs_dim), act (E, B, act_dim) returns (E, 2, B).
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, generators: list[torch.Generator],
                 hidden_dtype: torch.dtype = torch.float32):
        # each seed's generator initialises its Q1, then its Q2
        super().__init__([obs_dim + act_dim, hidden, hidden, 1], [g for g in generators for _ in (0, 1)],
                         hidden_dtype=hidden_dtype)

    def q(self, obs: torch.Tensor, act: torch.Tensor, params: list[torch.Tensor] | None = None) -> torch.Tensor:
        seeds, batch = obs.shape[0], obs.shape[1]
        x = torch.cat([obs, act], dim=-1).repeat_interleave(2, dim=0)
        out = self.forward_with(params or self.parameter_list(), x)
        return out.view(seeds, 2, batch)

    def q1(self, obs: torch.Tensor, act: torch.Tensor, params: list[torch.Tensor] | None = None) -> torch.Tensor:
        """Q1 only, (E, B): the actor's objective needs no Q2 forward."""
        params = params or self.parameter_list()
        first = [p[0::2] for p in params]
        return self.forward_with(first, torch.cat([obs, act], dim=-1)).squeeze(-1)
