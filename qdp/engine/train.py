"""The training loop: E seeds in lockstep, one env step and one update per seed per iteration.

Only env I/O loops over seeds (qdp.engine.envs); acting, the query rule, advice, buffers and the update are
batched. The run's state has owners that save and load themselves (docs/architecture.md); this module
composes them and keeps the step, the update and the loop.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from qdp.config import RunConfig, to_dict
from qdp.engine import checkpoint, health
from qdp.engine.advice import Advice
from qdp.engine.backends import default_expert_path
from qdp.engine.buffers import ReplayBuffer
from qdp.engine.envs import EnvGroup
from qdp.engine.episodes import EpisodeBook
from qdp.engine.evaluate import Evaluator, eval_rows, periodic_eval_seeds
from qdp.engine.health import NonFinite
from qdp.engine.policy_io import save_actors
from qdp.engine.rng import training_streams
from qdp.engine.rundir import AlreadyComplete, RunDir
from qdp.engine.runlog import Progress, run_record, stop_requests
from qdp.tasks import TaskCard

__all__ = ["AlreadyComplete", "Interrupted", "NonFinite", "Trainer", "default_expert_path"]


class Interrupted(Exception):
    """SIGTERM/SIGINT arrived; a checkpoint was written and the run can be resumed."""


class Trainer:
    """One run of `config` on `card`, writing under `out`. Call `run()`; it resumes a checkpoint if one exists.

    skip_if_complete: raise AlreadyComplete if, once the lock is held, the run is found completed (no --force).
    on_episode(trainer, k, row) is called after each logged episode; it may set `finish_early` to end the run.
    """

    def __init__(self, config: RunConfig, card: TaskCard, out: Path, expert: Path | None = None,
                 on_episode=None, checkpoint_every: int = 10_000, skip_if_complete: bool = False):
        self.config, self.card, self.on_episode, self.checkpoint_every = config, card, on_episode, checkpoint_every
        self.skip_if_complete, self.finish_early, self._stop = skip_if_complete, False, False
        self.dir = RunDir(out, config.seeds)
        self.device = dev = torch.device(config.device)
        if config.threads:
            torch.set_num_threads(config.threads)
        seeds, td3 = config.seeds, config.td3
        # a person's run renders, and its replay steps the same envs (LunarLander adds particle bodies when rendering)
        rendered = config.advice.advisor in ("human", "replay")
        self.env_group = EnvGroup(card, seeds, render_mode="rgb_array" if rendered else None)
        self.E, self.obs_dim, self.act_dim = len(seeds), self.env_group.obs_dim, self.env_group.act_dim
        self.streams = training_streams(seeds, self.act_dim, td3.batch_size, config.rng_chunk, dev)
        capacity = min(td3.buffer_size, config.total_steps)
        self.buffer = ReplayBuffer(self.E, capacity, self.obs_dim, self.act_dim, dev)
        self.advice = Advice.for_run(config, card, self.obs_dim, self.act_dim, capacity, self.streams, expert, dev,
                                     folder=self.dir.partial / f"seed{seeds[0]}", frame=self.env_group.envs[0].render)
        self.expert_path = self.advice.expert_path
        from qdp.engine.update import TD3Learner  # local: keeps import of this module light for the CLI

        self.learner = TD3Learner(config, self.obs_dim, self.act_dim, dev)
        self.learning_starts = int(td3.learning_starts_episodes * card.max_episode_steps)
        self.evaluator, self.eval_reset = Evaluator(card, self.E, dev), periodic_eval_seeds(seeds, config.eval_episodes)
        self.book, self.step, self.wall_offset = EpisodeBook(self.E), 0, 0.0

    partial = property(lambda self: self.dir.partial, doc="The run's work folder (logs, checkpoint).")
    human = property(lambda self: self.advice.human, doc="B_h (None without the advantage loss).")
    envs = property(lambda self: self.env_group.envs, doc="The per-seed env copies (a list).")
    obs = property(lambda self: self.env_group.obs, doc="Current observations (E, obs_dim), host float32.")

    def sigma(self, step: int) -> float:
        td3 = self.config.td3
        return td3.exploration_sigma * td3.exploration_decay ** (step // td3.exploration_decay_every)

    # ---- one step ----------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: torch.Tensor, sigma: float) -> torch.Tensor:
        """One step of acting for all seeds: obs (E, obs_dim) -> executed action (E, act_dim)."""
        agent = self.learner.actor(obs.unsqueeze(1)).squeeze(1)
        agent = (agent + sigma * self.streams["explore"].next()).clamp(-1.0, 1.0)
        return self.advice.act(obs, agent, self.learner.critic, self.step + 1)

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
        sigma, seeds, dev = self.sigma(self.step), self.config.seeds, self.device
        obs = torch.from_numpy(self.env_group.obs).to(dev)
        action = self.act(obs, sigma)
        action_np = action.cpu().numpy()
        health.check_action(action_np, seeds, self.step + 1, self.partial)
        next_obs, reward, terminated, done = self.env_group.step(action_np, self.book)
        self.buffer.add(obs, action, torch.from_numpy(reward).to(dev), torch.from_numpy(next_obs).to(dev),
                        torch.from_numpy(terminated).to(dev))
        health.check_observation(next_obs, seeds, self.step + 1)  # host numpy: no device sync
        self.step += 1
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
            health.check_episode(self.config.seeds[k], self.step, row["return"], td_loss[k], self.partial)
            self.dir.episode_logs[k].write(row)
            if self.on_episode is not None:
                self.on_episode(self, k, row)
            self.env_group.reset(k, int(self.book.episode[k]))
            self.book.start(k, self.step)

    # ---- the loop ----------------------------------------------------------------------------
    def run(self) -> None:
        self.prepare()
        config = self.config
        progress = Progress(config.total_steps, self.step,
                            f"{self.card.id}/{config.method} seeds {','.join(map(str, config.seeds))}")
        self._t0 = time.monotonic() - self.wall_offset
        with stop_requests(self._request_stop), progress:
            while self.step < config.total_steps and not self.finish_early:
                if self._stop:
                    self.save_checkpoint()
                    raise Interrupted(f"interrupted at step {self.step}; checkpoint in {self.partial}")
                self.step_once()
                if config.eval_every and self.step % config.eval_every == 0 and self.step < config.total_steps:
                    self._evaluate()
                if self.step % self.checkpoint_every == 0 and self.step < config.total_steps:
                    health.check_parameters(self.learner, config.seeds, self.step, self.partial)
                    self.save_checkpoint()
                progress.update(self.step, lambda: f"R_ep {self.advice.mean_r_episode():.1f}")
            health.check_parameters(self.learner, config.seeds, self.step, self.partial)
            self._evaluate()
            self._publish()

    def _wall(self) -> float:
        return time.monotonic() - self._t0

    def _request_stop(self, signum, frame) -> None:
        self._stop = True
        self.advice.interrupt()  # a person's prompt stops waiting

    def _evaluate(self) -> None:
        result = self.evaluator.run(self.learner.actor, self.eval_reset)
        for log, row in zip(self.dir.eval_logs, eval_rows(result, self.step, self.card.success_threshold,
                                                          self._wall())):
            log.write(row)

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
            self.dir.start(run_record(to_dict(self.config), self.card, self.expert_path, self.learner.effective()))
            self.advice.start()
            for k in range(self.E):
                self.env_group.reset(k, 0)

    def save_checkpoint(self) -> None:
        self.wall_offset = self._wall()
        checkpoint.save(self.dir.checkpoint, self.config, self.step, self.wall_offset, self.obs, self.parts())

    def load_checkpoint(self, path: Path) -> None:
        state = checkpoint.read(path, self.config, self.device)
        self.step, self.wall_offset = state["step"], state["wall_offset"]
        for name, part in self.parts().items():
            part.load_state_dict(state["parts"][name])
        self.env_group.restore(self.book.episode, self.book.episode_start, self.step, self.buffer.act, state["obs"],
                               self.partial)

    def _publish(self) -> None:
        """Final actors next to the logs, then everything to its declared place (qdp.engine.rundir)."""
        seeds = self.config.seeds
        save_actors(self.learner.actor, [self.partial / f"seed{s}" / "final.pt" for s in seeds], self.card.id,
                    self.obs_dim, self.act_dim, self.config.td3.hidden,
                    [{"seed": s, "steps": self.step, "method": self.config.method} for s in seeds])
        self.dir.publish()

    def close(self) -> None:
        self.advice.close()
        self.env_group.close()
        self.evaluator.close()
        self.dir.close()
