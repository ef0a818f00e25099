"""The training loop: E seeds in lockstep, one env step and one update per seed per iteration.

Only env I/O loops over seeds; acting, the query rule, advice, buffers and the update are batched.
Logs go to ``<out>/.partial-s<seeds>/`` while the run lives (with a checkpoint there) and are moved to
``<out>/seed<k>/`` when it completes, so declared outputs appear whole or not at all.
"""

from __future__ import annotations

import fcntl
import math
import os
import shutil
import signal
import sys
import time
from pathlib import Path

import numpy as np
import torch

from qdp import checkpoint, gates
from qdp.advisors import build_advisor, streams_of
from qdp.buffers import AdviceBuffer, ReplayBuffer
from qdp.config import ConfigError, RunConfig, to_dict
from qdp.evaluate import Evaluator
from qdp.policy_io import actor_state, file_sha256, load_policy, save_policy
from qdp.rng import Stream, derive_seed, reset_seed
from qdp.runlog import EPISODE_COLUMNS, EVAL_COLUMNS, CsvLog, Progress, git_revision, package_versions, write_json
from qdp.tasks import TaskCard, make_env


class Interrupted(Exception):
    """SIGTERM/SIGINT arrived; a checkpoint was written and the run can be resumed."""


class AlreadyComplete(Exception):
    """The run was completed (by another process) before this one took the folder's lock."""


class NonFinite(Exception):
    """A NaN or Inf appeared; the message names the seed, step and quantity."""


def eval_seeds(seeds: tuple[int, ...], episodes: int) -> np.ndarray:
    """(E, episodes) reset seeds for periodic evaluation; the same set at every evaluation."""
    return np.array([[derive_seed(s, "eval") % 2**31 + i for i in range(episodes)] for s in seeds], dtype=np.int64)


def default_expert_path(task: str, advisor: str) -> Path:
    """experts/<task>/expert.pt or subexpert.pt at the project root."""
    return Path(__file__).resolve().parent.parent / "experts" / task / f"{advisor}.pt"


class Trainer:
    """One run of `config` on `card`, writing under `out`. Call `run()`; it resumes a checkpoint if one exists."""

    def __init__(self, config: RunConfig, card: TaskCard, out: Path, expert: Path | None = None,
                 on_episode=None, checkpoint_every: int = 10_000, skip_if_complete: bool = False):
        self.config, self.card, self.out = config, card, Path(out)
        self.skip_if_complete = skip_if_complete
        """Raise AlreadyComplete if, once the lock is held, the run is found completed (no --force)."""
        # one work folder per seed group, so several jobs can fill one method folder
        self.partial = self.out / f".partial-s{'-'.join(map(str, config.seeds))}"
        self.on_episode = on_episode
        self.checkpoint_every = checkpoint_every
        self.device = torch.device(config.device)
        if config.threads:
            torch.set_num_threads(config.threads)
        seeds, td3, advice = config.seeds, config.td3, config.advice
        E = self.E = len(seeds)
        self.envs = [make_env(card) for _ in seeds]
        self.obs_dim = int(np.prod(self.envs[0].observation_space.shape))
        self.act_dim = int(np.prod(self.envs[0].action_space.shape))
        self.gate_threshold = card.return_gate if advice.return_gate is None else advice.return_gate
        self.uses_advisor = advice.gate != "never"
        self.advisor = None
        if self.uses_advisor:
            path = Path(expert) if expert else default_expert_path(card.id, advice.advisor)
            self.expert_path = path
            actor = load_policy(path, card.id, self.obs_dim, self.act_dim,
                                how_to_make=f"make one with `qdp pretrain --task {card.id} --out {path.parent}`")
            self.advisor = build_advisor(actor, advice, seeds, self.act_dim, config.rng_chunk, self.device)
        capacity = min(td3.buffer_size, config.total_steps)
        self.buffer = ReplayBuffer(E, capacity, self.obs_dim, self.act_dim, self.device)
        self.human = None
        if advice.advantage_loss:
            self.human = AdviceBuffer(E, capacity, self.obs_dim, self.act_dim, self.device)
        from qdp.update import TD3Learner  # local: keeps import of this module light for the CLI

        self.learner = TD3Learner(config, self.obs_dim, self.act_dim, self.device)
        chunk, dev = config.rng_chunk, self.device
        self.streams = {
            "explore": Stream(seeds, "explore", (self.act_dim,), "normal", chunk, dev),
            "batch": Stream(seeds, "batch", (td3.batch_size,), "uniform", chunk, dev, torch.float64),
            "smoothing": Stream(seeds, "smoothing", (td3.batch_size, self.act_dim), "normal", chunk, dev),
            "human_batch": Stream(seeds, "human_batch", (td3.batch_size,), "uniform", chunk, dev, torch.float64),
            "ask": Stream(seeds, "ask", (), "uniform", chunk, dev),
        }
        if self.advisor is not None:
            self.streams |= {f"advisor.{k}": s for k, s in streams_of(self.advisor).items()}
        self.queue = gates.empty_queue(E, advice.queue_len, advice.queue_prefill, dev)
        self.learning_starts = int(td3.learning_starts_episodes * card.max_episode_steps)
        self.evaluator = Evaluator(card, E, dev)
        self.eval_reset = eval_seeds(seeds, config.eval_episodes)
        self.episode_logs = [CsvLog(self.partial / f"seed{s}" / "episodes.csv", EPISODE_COLUMNS) for s in seeds]
        self.eval_logs = [CsvLog(self.partial / f"seed{s}" / "evals.csv", EVAL_COLUMNS) for s in seeds]
        # per-seed bookkeeping (host side: rewards come from the envs)
        self.step = 0
        self.wall_offset = 0.0
        self.r_episode = np.full(E, np.nan)
        self.episode = np.zeros(E, dtype=np.int64)        # completed episodes
        self.episode_start = np.zeros(E, dtype=np.int64)  # global step at which the current episode began
        self.ep_return = np.zeros(E)
        self.ep_raw = np.zeros(E)
        self.advice_total = np.zeros(E, dtype=np.int64)
        self.queries_total = np.zeros(E, dtype=np.int64)
        self._zero_episode_counters()
        self._stop = False
        self.finish_early = False
        """Set by an on_episode hook to end the run now (as if total_steps were reached)."""

    # ---- bookkeeping -------------------------------------------------------------------------
    def _zero_episode_counters(self, mask: np.ndarray | None = None) -> None:
        if mask is None:
            for n in checkpoint.COUNTERS:
                setattr(self, n, torch.zeros(self.E, device=self.device))
        else:
            m = torch.as_tensor(mask, device=self.device)
            for n in checkpoint.COUNTERS:
                getattr(self, n).masked_fill_(m, 0.0)

    def sigma(self, step: int) -> float:
        td3 = self.config.td3
        return td3.exploration_sigma * td3.exploration_decay ** (step // td3.exploration_decay_every)

    # ---- acting ------------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: torch.Tensor, sigma: float) -> torch.Tensor:
        """One step of acting for all seeds: obs (E, obs_dim) -> executed action (E, act_dim)."""
        advice = self.config.advice
        agent = self.learner.actor(obs.unsqueeze(1)).squeeze(1)
        agent = (agent + sigma * self.streams["explore"].next()).clamp(-1.0, 1.0)
        if not self.uses_advisor:
            return agent
        r_ep = self.r_episode_t
        if advice.gate == "qdp":
            q = self.learner.critic.q(obs.unsqueeze(1), agent.unsqueeze(1)).squeeze(2)
            i_s = gates.disagreement(q, advice.disagreement_abs)
            ask, self.queue = gates.qdp_query(i_s, self.queue, r_ep, self.gate_threshold)
            self.dis_sum += i_s
        else:
            ask = gates.bernoulli_query(self.streams["ask"].next(), advice.bernoulli_p, r_ep, self.gate_threshold)
        advised_action, given = self.advisor(obs, agent)
        far_enough = (advised_action - agent).abs().mean(dim=1) > advice.advice_min_gap
        use = ask & given & far_enough
        if advice.advice_budget is not None:  # advice so far (ended episodes + this one) below the cap
            use = use & (self.advice_total_t + self.advised < advice.advice_budget)
        self.asked += ask
        self.abstained += ask & ~given
        self.rejected += ask & given & ~far_enough
        self.advised += use
        if self.human is not None:
            self.human.add(obs, advised_action, use)
        return torch.where(use.unsqueeze(1), advised_action, agent)

    # ---- learning ----------------------------------------------------------------------------
    def learn(self) -> None:
        td3 = self.config.td3
        batch = self.buffer.sample(self.streams["batch"].next())
        noise = self.streams["smoothing"].next() * td3.target_noise
        advised = None
        if self.human is not None:
            obs_h, act_h = self.human.sample(self.streams["human_batch"].next())
            advised = (obs_h, act_h, self.human.size >= td3.batch_size)
        self.learner.update(batch, noise, advised)

    # ---- the loop ----------------------------------------------------------------------------
    def run(self) -> None:
        self._prepare()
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
        next_obs, rew, term = self._next_obs, self._rew, self._term
        done = []
        for k, env in enumerate(self.envs):
            o2, r, terminated, truncated, info = env.step(action_np[k])
            next_obs[k], rew[k], term[k] = o2, r, float(terminated)
            self.ep_return[k] += r
            self.ep_raw[k] += info["reward_raw"]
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
            self._finish_episodes(done, sigma, self._wall())
        if self.step >= self.learning_starts:
            self.learn()

    def _mean_r_episode(self) -> float:
        return float(np.nanmean(self.r_episode)) if self.episode.any() else float("nan")

    def _request_stop(self, signum, frame) -> None:
        self._stop = True

    def _finish_episodes(self, done: list[int], sigma: float, wall: float) -> None:
        advice = self.config.advice
        counters = {n: getattr(self, n).cpu().numpy() for n in checkpoint.COUNTERS}
        td_loss = self.learner.td_loss.cpu().numpy()
        for k in done:
            length = self.step - self.episode_start[k]
            self.episode[k] += 1
            self.advice_total[k] += int(counters["advised"][k])
            self.queries_total[k] += int(counters["asked"][k])
            self.r_episode[k] = gates.update_return_average(self.r_episode[k], self.ep_return[k],
                                                            advice.return_average, advice.return_ema)
            row = {
                "episode": int(self.episode[k]), "step": self.step, "length": int(length),
                "return": float(self.ep_return[k]), "return_raw": float(self.ep_raw[k]),
                "success": int(self.ep_raw[k] > self.card.success_threshold),
                "advice": int(counters["advised"][k]), "advice_cumulative": int(self.advice_total[k]),
                "queries": int(counters["asked"][k]), "queries_cumulative": int(self.queries_total[k]),
                "rejected_gap": int(counters["rejected"][k]), "abstained": int(counters["abstained"][k]),
                "sigma": sigma,
                "disagreement_mean": float(counters["dis_sum"][k] / length) if advice.gate == "qdp" else float("nan"),
                "r_episode": float(self.r_episode[k]), "wall_time": round(wall, 3),
            }
            if not math.isfinite(row["return"]):
                raise NonFinite(f"seed {self.config.seeds[k]}, step {self.step}: episode return is {row['return']}")
            if not math.isfinite(td_loss[k]):
                raise NonFinite(f"seed {self.config.seeds[k]}, step {self.step}: critic TD loss is {td_loss[k]}; "
                                f"the last good checkpoint is in {self.partial}")
            self.episode_logs[k].write(row)
            if self.on_episode is not None:
                self.on_episode(self, k, row)
            obs, _ = self.envs[k].reset(seed=reset_seed(self.config.seeds[k], int(self.episode[k])))
            self.obs[k] = obs
            self.episode_start[k] = self.step
            self.ep_return[k] = self.ep_raw[k] = 0.0
        mask = np.zeros(self.E, dtype=bool)
        mask[done] = True
        self._zero_episode_counters(mask)
        self._sync_r_episode()

    def _sync_r_episode(self) -> None:
        """The gate's copies of R_episode and of the advice total on the device; they change only when an episode
        ends."""
        self.r_episode_t = torch.as_tensor(self.r_episode, dtype=torch.float32, device=self.device)
        self.advice_total_t = torch.as_tensor(self.advice_total, dtype=torch.float32, device=self.device)

    def _evaluate(self, wall: float) -> None:
        result = self.evaluator.run(self.learner.actor, self.eval_reset)
        for k in range(self.E):
            self.eval_logs[k].write({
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
    def _prepare(self) -> None:
        self._t0 = time.monotonic()
        self.partial.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.partial / "lock", "w")  # held until the process ends
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(f"another process is training into {self.partial}; wait for it or stop it") from None
        # checked again under the lock: a process that finished meanwhile has published (and removed the
        # work folder and its lock file), so this one would otherwise start the same run over
        if self.skip_if_complete and (self.out / f"seed{self.config.seeds[-1]}" / "episodes.csv").exists():
            raise AlreadyComplete(f"{self.out} already holds a completed run")
        meta = {"config": to_dict(self.config), "task_card": self.card.__dict__, "versions": package_versions(),
                "git": git_revision(), "expert": str(getattr(self, "expert_path", "")) or None,
                "expert_sha256": file_sha256(self.expert_path) if self.uses_advisor else None}
        state_path = self.partial / "state.pt"
        if state_path.exists():
            self.load_checkpoint(state_path)
            print(f"resumed {self.partial} at step {self.step}", file=sys.stderr, flush=True)
        else:
            write_json(self.partial / "config.json", meta)
            for log in self.episode_logs + self.eval_logs:
                log.reset()
            self.obs = np.stack([env.reset(seed=reset_seed(s, 0))[0] for s, env in zip(self.config.seeds, self.envs)])
            self.obs = self.obs.astype(np.float32)
        self._sync_r_episode()
        self._next_obs = np.zeros_like(self.obs)
        self._rew = np.zeros(self.E, dtype=np.float32)
        self._term = np.zeros(self.E, dtype=np.float32)

    def save_checkpoint(self) -> None:
        checkpoint.save(self, self.partial / "state.pt")

    def load_checkpoint(self, path: Path) -> None:
        checkpoint.load(self, path)

    def _publish(self) -> None:
        """Final actors, config.json and the logs move to their declared places; the checkpoint goes."""
        for k, seed in enumerate(self.config.seeds):
            save_policy(self.partial / f"seed{seed}" / "final.pt", actor_state(self.learner.actor, k), self.card.id,
                        self.obs_dim, self.act_dim, self.config.td3.hidden,
                        meta={"seed": seed, "steps": self.step, "method": self.config.method})
        for seed in self.config.seeds:
            dest = self.out / f"seed{seed}"
            dest.mkdir(parents=True, exist_ok=True)
            for name in ("evals.csv", "final.pt", "episodes.csv"):  # episodes.csv last: it marks completion
                os.replace(self.partial / f"seed{seed}" / name, dest / name)
        for seed in self.config.seeds:
            shutil.copyfile(self.partial / "config.json", self.out / f"seed{seed}" / "config.json")
        os.replace(self.partial / "config.json", self.out / "config.json")
        shutil.rmtree(self.partial)

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.evaluator.close()
        if getattr(self, "_lock", None) is not None:
            self._lock.close()  # releases the folder lock
