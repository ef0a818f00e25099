"""Advisor backends by name (`advice.advisor`): which object answers, built with its noise models.

expert/subexpert: a pretrained policy file; human: a person at a window (qdp.engine.advice.person); replay and clone:
a person's recorded answers (qdp.engine.advice.log). The protocol and the noise models are in
qdp.engine.advice.advisors; this module only chooses and builds.
"""

from __future__ import annotations

import sys
from pathlib import Path

from qdp.engine.advice.advisors import Advisor, build_advisor, describe_advisor
from qdp.engine.policy_io import load_policy
from qdp.engine.rng import Stream
from qdp.files import ROOT


def default_expert_path(task: str, advisor: str) -> Path:
    """experts/<task>/expert.pt or subexpert.pt at the project root."""
    return ROOT / "experts" / task / f"{advisor}.pt"


def load_advisor(advice_cfg, card, expert: Path | None, obs_dim: int, act_dim: int, seeds: tuple[int, ...],
                 chunk: int, device, folder: Path | None = None, frame=None, total_steps: int = 0,
                 render_fps: float = 30.0) -> tuple[Advisor, dict[str, Stream], Path | None]:
    """The configured advisor of a run on `card`: (advisor chain, its streams by name, the policy file it read).

    expert/subexpert read a policy file (`expert`, else the shipped one; a missing or wrong file is a
    ConfigError that says how to make one); human opens a window (`frame()` is the env's picture at `render_fps`;
    the advice log goes to `folder`; `total_steps` for its status line); replay and clone read
    `advice.advice_log` (replay writes the rows it replays to `folder`'s advice log)."""
    backend, path = advice_cfg.advisor, None
    if backend in ("expert", "subexpert"):
        path = Path(expert) if expert else default_expert_path(card.id, backend)
        how = f"make one with `qdp pretrain --task {card.id} --out {path.parent}`"
        base = load_policy(path, card.id, obs_dim, act_dim, how_to_make=how)
    elif backend == "human":
        from qdp.engine.advice.person import HumanAdvisor  # pygame only for a person

        base = HumanAdvisor(card, advice_cfg, obs_dim, act_dim, frame, folder, device, total_steps, render_fps)
    elif backend == "replay":
        from qdp.engine.advice.log import ReplayAdvisor

        base = ReplayAdvisor(advice_cfg.advice_log, obs_dim, act_dim, device, folder)
    else:  # clone
        from qdp.engine.advice.log import fit_clone

        base, info = fit_clone(advice_cfg.advice_log, obs_dim, act_dim)
        print(f"clone advisor: fitted to {info['pairs']} answered prompts of {advice_cfg.advice_log} (MSE "
              f"{info['loss_first']:.4f} -> {info['loss_last']:.4f})", file=sys.stderr, flush=True)
    advisor, streams = build_advisor(base, advice_cfg, seeds, act_dim, chunk, device, obs_dim)
    print(f"qdp: advisor: {describe_advisor(advice_cfg, str(path or advice_cfg.advice_log or ''))}", file=sys.stderr,
          flush=True)
    return advisor, streams, path
