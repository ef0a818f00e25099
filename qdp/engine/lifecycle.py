"""Start, resume and finish of a run: the state owners a checkpoint saves, the checkpoint's save and load (with
the envs brought back), and publishing the final actors with the logs. `Trainer` (qdp.engine.train) inherits it.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from qdp.config import to_dict
from qdp.engine import checkpoint
from qdp.engine.loggers import RunLoggers
from qdp.engine.policy_io import save_actors
from qdp.provenance import run_record
from qdp.runfiles import POLICY, seed_dir


class RunLifecycle:
    """The parts of `Trainer` that are not the step: what a checkpoint holds, resume, publish, close."""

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
        self.loggers = RunLoggers(self.config, resume_step=self.step + 1 if self.step else None, out=self.dir.out)

    def save_checkpoint(self) -> None:
        self.wall_offset = self._wall()
        checkpoint.save(self.dir.checkpoint, self.config, self.step, self.wall_offset, self.obs, self.parts())
        self.loggers.flush()

    def load_checkpoint(self, path: Path) -> None:
        state = checkpoint.read(path, self.config, self.device)
        self.dir.check_record(state["config"])
        self.step, self.wall_offset = state["step"], state["wall_offset"]
        for name, part in self.parts().items():
            part.load_state_dict(state["parts"][name])
        self.env_group.restore(self.book.episode, self.book.episode_start, self.step, self.buffer.act, state["obs"],
                               self.partial)

    def publish(self) -> None:
        """Final actors next to the logs, then everything to its declared place (qdp.engine.rundir)."""
        seeds = self.config.seeds
        save_actors(self.learner.actor, [seed_dir(self.partial, s) / POLICY for s in seeds], self.card.id,
                    self.obs_dim, self.act_dim, self.config.td3.hidden,
                    [{"seed": s, "steps": self.step, "method": self.config.method} for s in seeds])
        self.loggers.flush()  # (the rows after the last checkpoint are final now)
        self.dir.publish()

    def close(self) -> None:
        self.loggers.close()
        self.advice.close()
        self.env_group.close()
        self.evaluator.close()
        self.dir.close()
