"""The training loop: E seeds in lockstep, one env step and one update per seed per iteration.

Only env I/O loops over seeds (qdp.engine.envs); acting, the query rule, advice, buffers and the update are
batched. The run's state has owners that save and load themselves (docs/architecture.md); this module
composes them and keeps the step and the loop. One step runs through about ten modules; docs/architecture.md,
"One step of training", lists each part in order as file and function (acting here -> qdp.engine.advice.pipeline ->
the env group and the buffers -> qdp.engine.update `TD3Learner.learn` -> qdp.engine.objectives `step`). Start,
resume and publish: qdp.engine.lifecycle.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from qdp.config import RunConfig
from qdp.engine import health
from qdp.engine.advice.pipeline import Advice, rule_logs
from qdp.engine.buffers import ReplayBuffer
from qdp.engine.envs import EnvGroup, training_render_mode
from qdp.engine.episodes import EpisodeBook, log_columns
from qdp.engine.evaluate import Evaluator, eval_return_rows, eval_rows, periodic_eval_seeds
from qdp.engine.lifecycle import RunLifecycle
from qdp.engine.loggers import RunLoggers
from qdp.engine.progress import Progress, stop_requests
from qdp.engine.rng import training_streams
from qdp.engine.rundir import RunDir
from qdp.runfiles import CHECKPOINT_EVERY
from qdp.tasks import TaskCard
from qdp.validation import check_run


class Interrupted(Exception):
    """SIGTERM/SIGINT arrived, or a person closed the advice window (`closed`); a checkpoint was written and the
    run can be resumed."""

    def __init__(self, message: str, closed: bool = False):
        super().__init__(message)
        self.closed = closed


class Trainer(RunLifecycle):
    """One run of `config` on `card`, writing under `out`. Call `run()`; it resumes a checkpoint if one exists.

    skip_if_complete: raise AlreadyComplete if, once the lock is held, the run is found completed (no --force).
    on_episode(trainer, k, row) is called after each logged episode; it may set `finish_early` to end the run.
    """

    def __init__(self, config: RunConfig, card: TaskCard, out: Path, expert: Path | None = None,
                 on_episode=None, checkpoint_every: int = CHECKPOINT_EVERY, skip_if_complete: bool = False):
        self.config, self.card, self.on_episode, self.checkpoint_every = config, card, on_episode, checkpoint_every
        self.skip_if_complete, self.finish_early, self._stop = skip_if_complete, False, False
        self.dir = RunDir(out, config.seeds, log_columns(rule_logs(config)))
        self.device = dev = torch.device(config.device)
        if config.threads:
            torch.set_num_threads(config.threads)
        seeds, td3 = config.seeds, config.td3
        self.env_group = EnvGroup(card, seeds, render_mode=training_render_mode(config.advice.advisor))
        self.E, self.obs_dim, self.act_dim = len(seeds), self.env_group.obs_dim, self.env_group.act_dim
        check_run(config, self.obs_dim, self.act_dim, card.max_episode_steps)  # before any big allocation
        self.streams = training_streams(seeds, self.act_dim, td3.batch_size, config.rng_chunk, dev)
        capacity = min(td3.buffer_size, config.total_steps)
        self.buffer = ReplayBuffer(self.E, capacity, self.obs_dim, self.act_dim, dev)
        self.advice = Advice.for_run(config, card, self.obs_dim, self.act_dim, capacity, self.streams, expert, dev,
                                     folder=self.dir.partial / f"seed{seeds[0]}", frame=self.env_group.envs[0].render,
                                     render_fps=self.env_group.render_fps)
        self.expert_path = self.advice.expert_path
        from qdp.engine.update import TD3Learner  # local: keeps import of this module light for the CLI
        self.learner = TD3Learner(config, self.obs_dim, self.act_dim, dev)
        self.learning_starts = int(td3.learning_starts_episodes * card.max_episode_steps)
        self.evaluator, self.eval_reset = Evaluator(card, self.E, dev), periodic_eval_seeds(seeds, config.eval_episodes)
        self.book, self.step, self.wall_offset = EpisodeBook(self.E), 0, 0.0
        self.loggers = RunLoggers()  # (its writers open in `prepare`, which knows the step a resume starts at)

    partial = property(lambda self: self.dir.partial, doc="The run's work folder (logs, checkpoint).")
    b_h = property(lambda self: self.advice.b_h, doc="B_h (None without the advantage loss).")
    envs = property(lambda self: self.env_group.envs, doc="The per-seed env copies (a list).")
    obs = property(lambda self: self.env_group.obs, doc="Current observations (E, obs_dim), host float32.")

    def sigma(self, step: int) -> float:  # the exploration noise's scale: sigma * decay^(step // decay_every)
        td3 = self.config.td3
        return td3.exploration_sigma * td3.exploration_decay ** (step // td3.exploration_decay_every)

    # ---- one step ----------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: torch.Tensor, sigma: float) -> torch.Tensor:
        """One step of acting for all seeds: obs (E, obs_dim) -> executed action (E, act_dim)."""
        own = self.learner.actor(obs.unsqueeze(1)).squeeze(1)
        agent = (own + sigma * self.streams["explore"].next()).clamp(-1.0, 1.0)
        return self.advice.act(obs, agent, self.learner.critic, self.step + 1, actor_action=own)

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
        if self.step >= self.learning_starts:  # one TD3 update per seed (qdp.engine.update)
            self.learner.learn(self.buffer, self.advice.b_h, self.streams)
            self.advice.learn()

    def end_episodes(self, done: list[int], sigma: float, wall: float) -> None:
        """Log the episodes that ended (seeds `done`), fold them into the advice totals, reset those envs."""
        counts = self.advice.episode_counts()
        td_loss = self.learner.td_loss.cpu().numpy()
        self.advice.end_episodes(done, counts, self.book.ep_return)
        for k in done:
            row = self.book.row(k, self.step, counts, self.advice, self.card.success_threshold, sigma, wall)
            health.check_episode(self.config.seeds[k], self.step, row["return"], td_loss[k], self.partial)
            self.dir.episode_logs[k].write(row)
            self.loggers.episode(k, row)
            if self.on_episode is not None:
                self.on_episode(self, k, row)
            self.env_group.reset(k, int(self.book.episode[k]))
            self.book.start(k, self.step)

    # ---- the loop ----------------------------------------------------------------------------
    def run(self) -> None:
        self.prepare()
        if self.config.advice.advisor == "human":
            self._prepare_learner()
        config = self.config
        progress = Progress(config.total_steps, self.step,
                            f"{self.card.id}/{config.method} seeds {','.join(map(str, config.seeds))}")
        self._t0 = time.monotonic() - self.wall_offset
        with stop_requests(self._request_stop), progress:
            while self.step < config.total_steps and not self.finish_early:
                if self._stop:
                    reason = self.advice.end_session()  # (a person's advice log: the session's last row)
                    self.save_checkpoint()
                    if reason == "closed":
                        raise Interrupted(f"the advice window was closed at step {self.step}: the session is saved "
                                          f"(checkpoint in {self.partial})", closed=True)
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
            self.publish()

    def _prepare_learner(self) -> None:
        """A person's run compiles the update before the window opens, saying so: else the window would freeze
        for a minute, silently, when learning starts (the first update compiles)."""
        compiled = self.learner.compiled
        if compiled is None:
            return
        print("qdp: preparing the learner: compiling its update before the window opens (about a minute the first "
              "time on a CPU, a few seconds from the compile cache)...", file=sys.stderr, flush=True)
        start = time.monotonic()
        compiled.warm_up(self.obs_dim, self.act_dim, advised=self.advice.b_h is not None)
        print(f"qdp: the learner is ready ({time.monotonic() - start:.0f} s); the window opens", file=sys.stderr,
              flush=True)

    def _wall(self) -> float:
        return time.monotonic() - self._t0

    def _request_stop(self, signum, frame) -> None:
        self._stop = True
        self.advice.interrupt()  # a person's prompt stops waiting

    def _evaluate(self) -> None:
        result = self.evaluator.run(self.learner.actor, self.eval_reset)
        for k, row in enumerate(eval_rows(result, self.step, self.card.success_threshold, self._wall())):
            self.dir.eval_logs[k].write(row)
            self.loggers.evaluation(k, row)
        per_episode = eval_return_rows(result, self.step, self.card.success_threshold, self.eval_reset)
        for log, rows in zip(self.dir.eval_return_logs, per_episode):
            for row in rows:
                log.write(row)
