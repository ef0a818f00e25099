"""Expert pretraining (docs/method.md §4 "Experts"): TD3 until the moving-average return reaches the card's targets.

The expert is the actor of the first seed whose R_episode (EMA of training returns) first reaches
`expert_target`; the sub-optimal expert likewise at `subexpert_target`. A target never reached is
filled by the best checkpoint seen (highest R_episode), and the record says so.

A card with `subexpert_level` instead of `subexpert_target` (a task whose reachable level is not
known beforehand) keeps a ladder of snapshots as the best R_episode rises, at least LADDER_RUNGS
apart; after training the sub-optimal expert is the rung closest to
random + level × (best − random), with the random policy's training return measured, not typed in.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from qdp import expert_check
from qdp.config import RunConfig, config_hash, to_dict
from qdp.engine import checkpoint
from qdp.engine.evaluate import Evaluator, eval_reset_seeds, random_policy_return
from qdp.engine.policy_io import actor_state, load_policy, save_policy
from qdp.engine.rundir import AlreadyComplete, RunDir
from qdp.engine.train import Trainer
from qdp.errors import ConfigError
from qdp.files import file_sha256, write_json
from qdp.runfiles import CHECKPOINT_EVERY, EPISODES, RECORD_EVAL_SEED, seed_dir
from qdp.tasks import TaskCard

LADDER_RUNGS = 50
"""Rungs are at least (expert_target - first R_episode) / LADDER_RUNGS apart."""


class TargetWatcher:
    """on_episode hook: saves candidates into the run's .partial folder as targets are reached."""

    def __init__(self, card: TaskCard, folder: Path):
        self.card, self.folder = card, folder
        self.state_path = folder / "pretrain.json"
        self.state = json.loads(self.state_path.read_text()) if self.state_path.exists() else {
            "expert": None, "subexpert": None, "best": None}
        self.state.setdefault("first", None)
        self.state.setdefault("ladder", [])
        self.by_level = card.subexpert_level is not None

    def __call__(self, trainer: Trainer, k: int, row: dict) -> None:
        ema, seed = row["r_episode"], trainer.config.seeds[k]
        info = {"seed": seed, "step": row["step"], "episode": row["episode"], "r_episode": ema}
        changed = False
        if self.state["first"] is None:
            self.state["first"] = ema
        targets = [("expert", self.card.expert_target)] + ([] if self.by_level else
                                                           [("subexpert", self.card.subexpert_target)])
        for name, target in targets:
            if self.state[name] is None and ema >= target:
                self._save(trainer, k, f"{name}_candidate.pt")
                self.state[name] = info | {"target_reached": True}
                changed = True
        if self.state["best"] is None or ema > self.state["best"]["r_episode"]:
            self._save(trainer, k, "best_candidate.pt")
            self.state["best"] = info
            changed = True
            if self.by_level:
                self._climb(trainer, k, info)
        if changed:
            write_json(self.state_path, self.state)
        if self.state["expert"] is not None and (self.by_level or self.state["subexpert"] is not None):
            trainer.finish_early = True

    def _climb(self, trainer: Trainer, k: int, info: dict) -> None:
        """Save a ladder rung if the new best is a rung's height above the last one."""
        ladder = self.state["ladder"]
        rung = max(abs(self.card.expert_target - self.state["first"]) / LADDER_RUNGS, 1e-6)
        if not ladder or info["r_episode"] >= ladder[-1]["r_episode"] + rung:
            name = f"rung{len(ladder):03d}.pt"
            self._save(trainer, k, f"ladder/{name}")
            ladder.append(info | {"file": name})

    def _save(self, trainer: Trainer, k: int, name: str) -> None:
        (self.folder / name).parent.mkdir(parents=True, exist_ok=True)
        save_policy(self.folder / name, actor_state(trainer.learner.actor, k), self.card.id, trainer.obs_dim,
                    trainer.act_dim, trainer.config.td3.hidden, meta={"seed": trainer.config.seeds[k]})


def pretrain(config: RunConfig, card: TaskCard, out: Path, eval_episodes: int = 20,
             checkpoint_every: int = CHECKPOINT_EVERY, finalize: bool = False) -> dict:
    """Train, then write out/expert.pt, out/subexpert.pt and out/expert.json; returns the record.

    The training logs go to out/run/; candidates live in out/.candidates/ until the record is written,
    so an interrupted pretraining resumes with what it had found. `finalize` trains nothing: it writes
    the experts from the candidates an unfinished (checkpointed) run has found so far, and copies its
    logs to run/seed<k>/episodes.partial.csv; the run can still be resumed afterwards.
    """
    out = Path(out)
    candidates = out / ".candidates"
    candidates.mkdir(parents=True, exist_ok=True)
    watcher = TargetWatcher(card, candidates)
    trainer = Trainer(config, card, out / "run", on_episode=watcher, checkpoint_every=checkpoint_every)
    done_log = RunDir.completion_marker(out / "run", config.seeds)
    try:
        if finalize:
            steps = _snapshot_unfinished(trainer, out)
        elif not done_log.exists():
            try:
                trainer.run()
                steps = trainer.step
            except AlreadyComplete:  # the training run's publish had been interrupted: it is finished now
                steps = int(pd.read_csv(done_log)["step"].iloc[-1])
        else:
            steps = int(pd.read_csv(done_log)["step"].iloc[-1])
        record = finish(config, card, out, watcher.state, trainer.obs_dim, trainer.act_dim, eval_episodes, steps)
        record["training_complete"] = not finalize
        write_json(out / "expert.json", record)
    finally:
        trainer.close()
    return record


def _snapshot_unfinished(trainer: Trainer, out: Path) -> int:
    """Copy an unfinished run's logs beside the experts; returns its checkpointed step."""
    import shutil

    state_path = trainer.dir.checkpoint
    if not state_path.exists():
        raise ConfigError(f"--finalize needs an unfinished run's checkpoint, and {state_path} does not exist")
    step = int(checkpoint.read(state_path, trainer.config, trainer.device)["step"])  # refuses another config
    for seed in trainer.config.seeds:
        source = seed_dir(trainer.partial, seed) / EPISODES
        dest = seed_dir(out / "run", seed) / "episodes.partial.csv"
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, dest)
    return step


def finish(config: RunConfig, card: TaskCard, out: Path, found: dict, obs_dim: int, act_dim: int,
           eval_episodes: int, steps: int) -> dict:
    """Evaluate the candidates, move them to expert.pt / subexpert.pt and write expert.json."""
    candidates = out / ".candidates"
    if found["best"] is None:
        raise ConfigError(f"pretraining of '{card.id}' completed no episode; raise --total-steps")
    record = {"task": card.id, "config": to_dict(config), "config_sha256": config_hash(to_dict(config)),
              "steps_trained": steps,
              "evaluation": {"episodes": eval_episodes, "first_reset_seed": RECORD_EVAL_SEED,
                             "deterministic": True, "return": "raw environment return"}}
    chosen = {}
    for name in ("expert", "subexpert"):
        info, source = found[name], candidates / f"{name}_candidate.pt"
        if info is None:  # target never reached: the best checkpoint stands in
            info, source = found["best"] | {"target_reached": False}, candidates / "best_candidate.pt"
        chosen[name] = info, source
    if card.subexpert_level is not None:
        chosen["subexpert"], record["subexpert_choice"] = _rung_at_level(card, found, candidates)
    for name in ("expert", "subexpert"):
        info, source = chosen[name]
        actor = load_policy(source, card.id, obs_dim, act_dim)
        evaluator = Evaluator(card, 1, actor.weights[0].device)
        result = evaluator.run(actor, eval_reset_seeds(RECORD_EVAL_SEED, eval_episodes))
        evaluator.close()
        dest = out / f"{name}.pt"
        save_policy(dest, {k: v[0] for k, v in actor.state_dict().items()}, card.id, obs_dim, act_dim,
                    config.td3.hidden, meta=info)
        raw = result["return_raw"][0]
        record[name] = info | {
            "target": card.expert_target if name == "expert" else
            card.subexpert_target if card.subexpert_level is None else record["subexpert_choice"]["goal"],
            "eval_mean": float(raw.mean()), "eval_std": float(raw.std()),
            "eval_shaped_mean": float(result["return"][0].mean()),
            "eval_returns": [float(x) for x in raw], "file": dest.name, "sha256": file_sha256(dest),
        }
    mean, std = random_policy_return(card, eval_episodes, RECORD_EVAL_SEED)
    record["random"] = {"eval_mean": mean, "eval_std": std, "episodes": eval_episodes,
                        "first_reset_seed": RECORD_EVAL_SEED}
    record["problems"] = expert_check.problems(record, card.expert_target)
    write_json(out / "expert.json", record)
    return record


def _rung_at_level(card: TaskCard, found: dict, candidates: Path) -> tuple[tuple[dict, Path], dict]:
    """The ladder rung closest to random + level x (best - random) in training (shaped) return."""
    ladder = found.get("ladder") or []
    if not ladder:
        raise RuntimeError(f"pretraining of '{card.id}' saved no ladder rung; raise --total-steps")
    random_mean, _ = random_policy_return(card, reward="shaped")
    goal = random_mean + card.subexpert_level * (found["best"]["r_episode"] - random_mean)
    rung = min(ladder, key=lambda r: abs(r["r_episode"] - goal))
    info = {k: v for k, v in rung.items() if k != "file"} | {"target_reached": rung["r_episode"] >= goal}
    choice = {"level": card.subexpert_level, "random_shaped_return": random_mean, "goal": goal,
              "rungs": len(ladder)}
    return (info, candidates / "ladder" / rung["file"]), choice
