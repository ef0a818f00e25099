"""Advisor backends by name (`advice.advisor`, registered in qdp.plugins): which object answers, built with its
noise models.

expert/subexpert: a pretrained policy file; human: a person at a window (qdp.engine.advice.person); replay and clone:
a person's recorded answers (qdp.engine.advice.log); a plugin's advisor by its registered name. Each backend is a
class whose `create(AdvisorContext)` returns the base advisor (an `Advisor`, or a policy module). The protocol and the
noise models are in qdp.engine.advice.advisors; this module only chooses and builds.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import torch

from qdp import plugins
from qdp.engine.advice.advisors import Advisor, PolicyAdvisor, build_advisor, describe_advisor
from qdp.engine.networks import Actor
from qdp.engine.policy_io import load_policy
from qdp.engine.rng import Stream
from qdp.errors import ConfigError
from qdp.expert_check import check_file, refusal
from qdp.files import ROOT


def default_expert_path(task: str, advisor: str) -> Path:
    """experts/<task>/expert.pt or subexpert.pt at the project root."""
    return ROOT / "experts" / task / f"{advisor}.pt"


@dataclass
class AdvisorContext:
    """What an advisor is built from: its registered `name`, the run's `advice.*` config and its own settings (an
    attribute view of `plugin.<name>.*`), the task `card`, the spaces, the seeds, the device, `expert` (the file
    `qdp train --expert` names, or None), the run folder's advice-log `folder`, `frame()` (the env's picture, for a
    window), the run's `total_steps`, the env's `render_fps`. `create` may set `source` (what the answers come from,
    for the run's first lines and its record's expert file)."""

    name: str
    config: object
    settings: object
    card: object
    obs_dim: int
    act_dim: int
    seeds: tuple[int, ...]
    device: torch.device
    expert: Path | None = None
    folder: Path | None = None
    frame: object = None
    total_steps: int = 0
    render_fps: float = 30.0
    source: Path | None = None


class ExpertAdvisor:
    """A pretrained policy file: `--expert`, else experts/<task>/<advisor>.pt (`expert` or `subexpert`)."""

    @classmethod
    def create(cls, context: AdvisorContext):
        path = Path(context.expert) if context.expert else default_expert_path(context.card.id, context.name)
        how = f"make one with `qdp pretrain --task {context.card.id} --out {path.parent}`"
        context.source = path
        policy = load_policy(path, context.card.id, context.obs_dim, context.act_dim, how_to_make=how)
        found = check_file(path, context.name, context.card.expert_target) if context.config.expert_check else []
        if found:
            raise ConfigError(refusal(found, f"advisor {context.name} ({path})"))
        return policy


class PersonBackend:
    """A person at a window (qdp.engine.advice.person; one seed)."""

    @classmethod
    def create(cls, context: AdvisorContext):
        from qdp.engine.advice.person import HumanAdvisor  # pygame only for a person

        return HumanAdvisor(context.card, context.config, context.obs_dim, context.act_dim, context.frame,
                            context.folder, context.device, context.total_steps, context.render_fps)


class ReplayBackend:
    """A recorded person's answers (`advice.advice_log`), prompt by prompt."""

    @classmethod
    def create(cls, context: AdvisorContext):
        from qdp.engine.advice.log import ReplayAdvisor

        return ReplayAdvisor(context.config.advice_log, context.obs_dim, context.act_dim, context.device,
                             context.folder)


class CloneBackend:
    """A policy fitted by behaviour cloning to a recorded person's answers (`advice.advice_log`)."""

    @classmethod
    def create(cls, context: AdvisorContext):
        from qdp.engine.advice.log import fit_clone

        log = context.config.advice_log
        base, info = fit_clone(log, context.obs_dim, context.act_dim)
        print(f"clone advisor: fitted to {info['pairs']} answered prompts of {log} (MSE "
              f"{info['loss_first']:.4f} -> {info['loss_last']:.4f})", file=sys.stderr, flush=True)
        return base


class ModuleAdvisor(Advisor):
    """Any policy module mapping obs (E, obs_dim) to actions (E, act_dim) in [-1, 1], shared by the seeds."""

    def __init__(self, module, device: torch.device):
        self.module = module.to(device) if hasattr(module, "to") else module

    def __call__(self, obs, agent, ask, step, may=None):
        with torch.no_grad():
            advice = torch.as_tensor(self.module(obs), dtype=obs.dtype, device=obs.device)
        if advice.shape != agent.shape:
            raise ValueError(f"the advisor's policy returned actions of shape {tuple(advice.shape)} for observations "
                             f"of shape {tuple(obs.shape)}; expected {tuple(agent.shape)}")
        return advice.clamp(-1.0, 1.0), torch.ones(obs.shape[0], dtype=torch.bool, device=obs.device)


def load_advisor(run_config, card, expert: Path | None, obs_dim: int, act_dim: int, device,
                 folder: Path | None = None, frame=None, render_fps: float = 30.0
                 ) -> tuple[Advisor, dict[str, Stream], Path | None]:
    """The configured advisor of a run of RunConfig `run_config` on `card`: (advisor chain, its streams by name, the
    file it read, if any). The registered backend's `create` builds the base (expert/subexpert read `expert`, else
    the shipped file: a missing or wrong file is a ConfigError that says how to make one; human opens a window on
    `frame()` at `render_fps`, its advice log in `folder`; replay and clone read `advice.advice_log`); the noise
    models go around it."""
    advice_cfg = run_config.advice
    part = plugins.get("advisor", advice_cfg.advisor)
    values = plugins.plugin_settings(part, dict(run_config.plugin.get(advice_cfg.advisor, {})))
    context = AdvisorContext(advice_cfg.advisor, advice_cfg, plugins.settings_view(values), card, obs_dim, act_dim,
                             tuple(run_config.seeds), device, Path(expert) if expert else None, folder, frame,
                             run_config.total_steps, render_fps)
    base = part.load().create(context)
    if not isinstance(base, (Advisor, Actor)):
        if not callable(base):
            raise TypeError(f"advisor '{part.name}' ({part.origin}): create() returned {type(base).__name__}, "
                            "neither an Advisor nor a policy")
        base = ModuleAdvisor(base, device)
    elif isinstance(base, Actor):
        base = PolicyAdvisor(base, device)
    advisor, streams = build_advisor(base, advice_cfg, run_config.seeds, act_dim, run_config.rng_chunk, device,
                                     obs_dim)
    source = context.source or advice_cfg.advice_log or ""
    print(f"qdp: advisor: {describe_advisor(advice_cfg, str(source))}", file=sys.stderr, flush=True)
    return advisor, streams, context.source
