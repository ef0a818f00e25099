"""The training loop: E seeds in lockstep, one env step and one update per seed per iteration.

Only env I/O loops over seeds; acting, the query rule, advice, buffers and the update are batched. The
run's state has owners, each saving and loading itself: the learner (qdp.update), B (qdp.buffers), the
random streams (qdp.rng), the advice path with B_h (qdp.advice), the episode book (qdp.episodes) and
the run directory with its logs (qdp.rundir); this module composes them.
"""

from __future__ import annotations

import math
import signal
import sys
import time
from pathlib import Path

import numpy as np
import torch

from qdp import checkpoint
from qdp.advice import Advice
from qdp.advisors import build_advisor
from qdp.buffers import AdviceBuffer, ReplayBuffer
from qdp.config import ConfigError, RunConfig, to_dict
from qdp.episodes import EpisodeBook
from qdp.evaluate import Evaluator, periodic_eval_seeds
from qdp.gates import empty_queue
from qdp.policy_io import actor_state, file_sha256, load_policy, save_policy
from qdp.rng import Stream, Streams, reset_seed
from qdp.rundir import AlreadyComplete, RunDir
from qdp.runlog import Progress, git_revision, package_versions
from qdp.tasks import TaskCard, make_env

__all__ = ["AlreadyComplete", "Interrupted", "NonFinite", "Trainer", "default_expert_path"]


class Interrupted(Exception):
    """SIGTERM/SIGINT arrived; a checkpoint was written and the run can be resumed."""


class NonFinite(Exception):
    """A NaN or Inf appeared; the message names the seed, step and quantity."""


def default_expert_path(task: str, advisor: str) -> Path:
    """experts/<task>/expert.pt or subexpert.pt at the project root."""
    return Path(__file__).resolve().parent.parent / "experts" / task / f"{advisor}.pt"


class Trainer:
    """One run of `config` on `card`, writing under `out`. Call `run()`; it resumes a checkpoint if one exists."""

    def __init__(self, config: RunConfig, card: TaskCard, out: Path, expert: Path | None = None,
                 on_episode=None, checkpoint_every: int = 10_000, skip_if_complete: bool = False):
        self.config, self.card = config, card
        self.skip_if_complete = skip_if_complete
        """Raise AlreadyComplete if, once the lock is held, the run is found completed (no --force)."""
        self.dir = RunDir(out, config.seeds)
        self.on_episode, self.checkpoint_every = on_episode, checkpoint_every
        self.device = dev = torch.device(config.device)
        if config.threads:
            torch.set_num_threads(config.threads)
        seeds, td3, advice = config.seeds, config.td3, config.advice
        E = self.E = len(seeds)
        self.envs = [make_env(card) for _ in seeds]
        self.obs_dim = int(np.prod(self.envs[0].observation_space.shape))
        self.act_dim = int(np.prod(self.envs[0].action_space.shape))
        chunk = config.rng_chunk
        self.streams = Streams(
            explore=Stream(seeds, "explore", (self.act_dim,), "normal", chunk, dev),
            batch=Stream(seeds, "batch", (td3.batch_size,), "uniform", chunk, dev, torch.float64),
            smoothing=Stream(seeds, "smoothing", (td3.batch_size, self.act_dim), "normal", chunk, dev),
            human_batch=Stream(seeds, "human_batch", (td3.batch_size,), "uniform", chunk, dev, torch.float64),
            ask=Stream(seeds, "ask", (), "uniform", chunk, dev),
        )
        advisor, self.expert_path = None, None
        if advice.gate != "never":
            self.expert_path = Path(expert) if expert else default_expert_path(card.id, advice.advisor)
            how = f"make one with `qdp pretrain --task {card.id} --out {self.expert_path.parent}`"
            actor = load_policy(self.expert_path, card.id, self.obs_dim, self.act_dim, how_to_make=how)
            advisor, advisor_streams = build_advisor(actor, advice, seeds, self.act_dim, chunk, dev)
            self.streams.update(advisor_streams)
        capacity = min(td3.buffer_size, config.total_steps)
        self.buffer = ReplayBuffer(E, capacity, self.obs_dim, self.act_dim, dev)
        human = AdviceBuffer(E, capacity, self.obs_dim, self.act_dim, dev) if advice.advantage_loss else None
        threshold = card.return_gate if advice.return_gate is None else advice.return_gate
        self.advice = Advice(advice, threshold, E, empty_queue(E, advice.queue_len, advice.queue_prefill, dev),
                             advisor, human, self.streams["ask"], dev)
        from qdp.update import TD3Learner  # local: keeps import of this module light for the CLI

        self.learner = TD3Learner(config, self.obs_dim, self.act_dim, dev)
        self.learning_starts = int(td3.learning_starts_episodes * card.max_episode_steps)
        self.evaluator = Evaluator(card, E, dev)
        self.eval_reset = periodic_eval_seeds(seeds, config.eval_episodes)
        self.book = EpisodeBook(E)
        self.step = 0
        self.wall_offset = 0.0
        self._stop = False
        self.finish_early = False
        """Set by an on_episode hook to end the run now (as if total_steps were reached)."""

    @property
    def partial(self) -> Path:
        """The run's work folder (logs and checkpoint while it lives)."""
        return self.dir.partial

    @property
    def human(self) -> AdviceBuffer | None:
        """B_h (None without the advantage loss)."""
        return self.advice.human

    def sigma(self, step: int) -> float:
        td3 = self.config.td3
        return td3.exploration_sigma * td3.exploration_decay ** (step // td3.exploration_decay_every)

    # ---- one step ----------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: torch.Tensor, sigma: float) -> torch.Tensor:
        """One step of acting for all seeds: obs (E, obs_dim) -> executed action (E, act_dim)."""
        agent = self.learner.actor(obs.unsqueeze(1)).squeeze(1)
        agent = (agent + sigma * self.streams["explore"].next()).clamp(-1.0, 1.0)
        return self.advice.act(obs, agent, self.learner.critic)

    def learn(self) -> None:
        td3, human = self.config.td3, self.advice.human
        batch = self.buffer.sample(self.streams["batch"].next())
        noise = self.streams["smoothing"].next() * td3.target_noise
        advised = None
        if human is not None:
            obs_h, act_h = human.sample(self.streams["human_batch"].next())
            advised = (obs_h, act_h, human.size >= td3.batch_size)
        self.learner.update(batch, noise, advised)

    def step_once(self) -> None:
        """One env step for every seed, then (once learning has started) one update per seed."""
        sigma = self.sigma(self.step)
        obs_t = torch.from_numpy(self.obs).to(self.device)
        action = self.act(obs_t, sigma)
        action_np = action.cpu().numpy()
        if not np.isfinite(action_np).all():  # before the env turns it into a "bad observation"
            bad = [self.config.seeds[k] for k in np.flatnonzero(~np.isfinite(action_np).all(axis=1))]
            raise NonFinite(f"seed(s) {bad}, step {self.step + 1}: non-finite action from the actor (the networks "
                            f"diverged: lower td3.actor_lr / td3.critic_lr); the last good checkpoint is in "
                            f"{self.partial}")
        next_obs, rew, term, book = self._next_obs, self._rew, self._term, self.book
        done = []
        for k, env in enumerate(self.envs):
            o2, r, terminated, truncated, info = env.step(action_np[k])
            next_obs[k], rew[k], term[k] = o2, r, float(terminated)
            book.ep_return[k] += r
            book.ep_raw[k] += info["reward_raw"]
            if terminated or truncated:
                done.append(k)
        self.buffer.add(obs_t, action, torch.from_numpy(rew).to(self.device),
                        torch.from_numpy(next_obs).to(self.device), torch.from_numpy(term).to(self.device))
        if not np.isfinite(next_obs).all():  # host numpy: no device sync
            bad = [self.config.seeds[k] for k in np.flatnonzero(~np.isfinite(next_obs).all(axis=1))]
            raise NonFinite(f"seed(s) {bad}, step {self.step + 1}: non-finite observation from the env")
        self.step += 1
        self.obs = next_obs.copy()
        if done:
            self.end_episodes(done, sigma, self._wall())
        if self.step >= self.learning_starts:
            self.learn()

    def end_episodes(self, done: list[int], sigma: float, wall: float) -> None:
        """Log the episodes that ended (seeds `done`), fold them into the advice totals, reset those envs."""
        counts = self.advice.episode_counts()
        td_loss = self.learner.td_loss.cpu().numpy()
        self.advice.end_episodes(done, counts, self.book.ep_return)
        for k in done:
            row = self.book.row(k, self.step, counts, self.advice, self.card.success_threshold, sigma, wall)
            if not math.isfinite(row["return"]):
                raise NonFinite(f"seed {self.config.seeds[k]}, step {self.step}: episode return is {row['return']}")
            if not math.isfinite(td_loss[k]):
                raise NonFinite(f"seed {self.config.seeds[k]}, step {self.step}: critic TD loss is {td_loss[k]}; "
                                f"the last good checkpoint is in {self.partial}")
            self.dir.episode_logs[k].write(row)
            if self.on_episode is not None:
                self.on_episode(self, k, row)
            obs, _ = self.envs[k].reset(seed=reset_seed(self.config.seeds[k], int(self.book.episode[k])))
            self.obs[k] = obs
            self.book.start(k, self.step)

    # ---- the loop ----------------------------------------------------------------------------
    def run(self) -> None:
        self.prepare()
        config = self.config
        label = f"{self.card.id}/{config.method} seeds {','.join(map(str, config.seeds))}"
        progress = Progress(config.total_steps, self.step, label)
        handlers = {sig: signal.signal(sig, self._request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
        self._t0 = time.monotonic() - self.wall_offset
        try:
            while self.step < config.total_steps and not self.finish_early:
                if self._stop:
                    self.wall_offset = self._wall()
                    self.save_checkpoint()
                    raise Interrupted(f"interrupted at step {self.step}; checkpoint in {self.partial}")
                self.step_once()
                if config.eval_every and self.step % config.eval_every == 0 and self.step < config.total_steps:
                    self._evaluate(self._wall())
                if self.step % self.checkpoint_every == 0 and self.step < config.total_steps:
                    self._check_finite()
                    self.wall_offset = self._wall()
                    self.save_checkpoint()
                progress.update(self.step, lambda: f"R_ep {self._mean_r_episode():.1f}")
            self._check_finite()
            self._evaluate(self._wall())
            self._publish()
        finally:
            progress.close()
            for sig, handler in handlers.items():
                signal.signal(sig, handler)

    def _wall(self) -> float:
        return time.monotonic() - self._t0

    def _mean_r_episode(self) -> float:
        return float(np.nanmean(self.advice.r_episode)) if self.book.episode.any() else float("nan")

    def _request_stop(self, signum, frame) -> None:
        self._stop = True

    def _evaluate(self, wall: float) -> None:
        result = self.evaluator.run(self.learner.actor, self.eval_reset)
        for k in range(self.E):
            self.dir.eval_logs[k].write({
                "step": self.step, "episodes": self.config.eval_episodes,
                "return_mean": float(result["return"][k].mean()), "return_std": float(result["return"][k].std()),
                "return_raw_mean": float(result["return_raw"][k].mean()),
                "return_raw_std": float(result["return_raw"][k].std()),
                "success_rate": float((result["return_raw"][k] > self.card.success_threshold).mean()),
                "wall_time": round(wall, 3),
            })

    def _check_finite(self) -> None:
        for name, module in (("actor", self.learner.actor), ("critic", self.learner.critic)):
            for p in module.parameters():
                bad = ~torch.isfinite(p.detach()).flatten(1).all(dim=1)
                if bad.any():
                    groups = torch.nonzero(bad).flatten().tolist()
                    per_seed = 2 if name == "critic" else 1
                    seeds = sorted({self.config.seeds[g // per_seed] for g in groups})
                    raise NonFinite(f"seed(s) {seeds}, step {self.step}: non-finite {name} parameters; "
                                    f"the last good checkpoint is in {self.partial}")

    # ---- start, resume, finish ---------------------------------------------------------------
    def parts(self) -> dict:
        """The state owners a checkpoint saves, by name (each has state_dict / load_state_dict)."""
        return {"learner": self.learner, "buffer": self.buffer, "streams": self.streams, "advice": self.advice,
                "episodes": self.book, "logs": self.dir}

    def prepare(self) -> None:
        """Lock the work folder, then resume its checkpoint or start fresh (run() calls it; so may a bench)."""
        self._t0 = time.monotonic()
        self.dir.lock(self.skip_if_complete)
        if self.dir.checkpoint.exists():
            self.load_checkpoint(self.dir.checkpoint)
            print(f"resumed {self.partial} at step {self.step}", file=sys.stderr, flush=True)
        else:
            self.dir.start({"config": to_dict(self.config), "task_card": self.card.__dict__,
                            "versions": package_versions(), "git": git_revision(),
                            "expert": str(self.expert_path) if self.expert_path else None,
                            "expert_sha256": file_sha256(self.expert_path) if self.expert_path else None})
            self.obs = np.stack([env.reset(seed=reset_seed(s, 0))[0] for s, env in zip(self.config.seeds, self.envs)])
            self.obs = self.obs.astype(np.float32)
        self._next_obs = np.zeros_like(self.obs)
        self._rew = np.zeros(self.E, dtype=np.float32)
        self._term = np.zeros(self.E, dtype=np.float32)

    def save_checkpoint(self) -> None:
        checkpoint.save(self.dir.checkpoint, self.config, self.step, self.wall_offset, self.obs, self.parts())

    def load_checkpoint(self, path: Path) -> None:
        state = checkpoint.read(path, self.config, self.device)
        short = self.dir.short_logs(state["parts"]["logs"])
        if short:  # rows the checkpoint counts are gone: resuming would log episodes that are not there
            raise ConfigError(f"checkpoint {path} records more log rows than {', '.join(short)} holds; the logs "
                              f"were cut after the checkpoint was written: delete {self.partial} to start over")
        self.step, self.wall_offset = state["step"], state["wall_offset"]
        for name, part in self.parts().items():
            part.load_state_dict(state["parts"][name])
        self.obs = checkpoint.replay_current_episodes(self.envs, self.config.seeds, self.book.episode,
                                                      self.book.episode_start, self.step, self.buffer.act,
                                                      state["obs"], self.partial)

    def _publish(self) -> None:
        """Final actors next to the logs, then everything to its declared place (qdp.rundir)."""
        for k, seed in enumerate(self.config.seeds):
            save_policy(self.partial / f"seed{seed}" / "final.pt", actor_state(self.learner.actor, k), self.card.id,
                        self.obs_dim, self.act_dim, self.config.td3.hidden,
                        meta={"seed": seed, "steps": self.step, "method": self.config.method})
        self.dir.publish()

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.evaluator.close()
        self.dir.close()
