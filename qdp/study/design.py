"""The study configuration (config/*.yaml) mirrored in Python; config/schema.yaml is its source of truth.

`tests/test_study_config.py` asserts that the two agree key by key (names and defaults).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, fields

from qdp.errors import ConfigError
from qdp.tasks import get_card


@dataclass(frozen=True)
class StudyConfig:
    """What a study runs: tasks, methods, seeds and budgets (not threads or resources: Snakemake's profiles/)."""

    name: str = "default"
    """Name of this study; results go to results/<name>/, reports/<name>/ and logs/<name>/."""
    tasks: tuple[str, ...] = ("pendulum", "lunarlander", "bipedal_hardcore", "walker2d")
    """Task card ids (envs/<task>.yaml)."""
    methods: tuple[str, ...] = ("td3", "phrl", "qdp-hrl", "qdp-subhrl")
    """Methods to run on every task - td3, phrl, qdp-hrl, qdp-subhrl, or a name from `variants`."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """Seeds of every (task, method)."""
    task_seeds: dict = field(default_factory=dict)
    """Per-task override of `seeds` (task id -> seeds)."""
    seed_group: int = 3
    """Seeds trained together in one job (the engine is batched over seeds)."""
    task_seed_group: dict = field(default_factory=dict)
    """Per-task override of `seed_group` (task id -> seeds per job)."""
    budget: str = "default"
    """Which entry of each task card's `budgets` gives the env steps per seed."""
    steps: dict = field(default_factory=dict)
    """Per-task override of env steps per seed (task id -> steps)."""
    eval_every: int = 5000
    """Env steps between deterministic evaluations (0 - only at the end)."""
    eval_episodes: int = 10
    """Episodes per deterministic evaluation."""
    checkpoint_every: int = 10000
    """Env steps between checkpoints of a training or pretraining job (it resumes from the last one)."""
    experts_dir: str = "experts"
    """Folder with <task>/expert.pt, subexpert.pt, expert.json. The shipped experts are in experts/."""
    pretrain_steps: dict = field(default_factory=dict)
    """Env steps of expert pretraining per task, used only when an expert is missing or forced."""
    pretrain_seeds: tuple[int, ...] = (0, 1, 2)
    """Seeds trained in lockstep when pretraining an expert (the first to reach a target gives it)."""
    set: dict = field(default_factory=dict)
    """Extra `--set key=value` overrides passed to every training run (see `qdp keys`)."""
    task_set: dict = field(default_factory=dict)
    """Per-task `--set` overrides (task id -> {key - value}), applied after `set` and before a variant's own."""
    variants: dict = field(default_factory=dict)
    """Named method variants for ablations - name -> {method, set, match_advice}; the set overrides go to qdp train."""
    claims: str = "analysis/reference/paper_claims.yaml"
    """The claims file the report judges (the paper's; the query-rule zoo's is zoo_claims.yaml beside it)."""
    smoothing_window: int = 10
    """Episodes in the moving average of the reward curves."""
    random_episodes: int = 20
    """Episodes of the uniformly random policy measured per task (score normalisation)."""
    bootstrap_reps: int = 2000
    """Bootstrap resamples for every interval in the report."""
    bootstrap_seed: int = 0
    """Random state of the bootstrap."""

    @classmethod
    def from_dict(cls, data: dict) -> StudyConfig:
        """From a (schema-validated) Snakemake config; unknown keys are a ConfigError naming them."""
        data = dict(data)
        if "profile" in data:  # the key's old name: "profile" now means Snakemake's profiles/ only
            old = data.pop("profile")
            if data.get("name", "default") not in ("default", old):
                raise ConfigError(f"the study config gives both `name: {data['name']}` and its old name "
                                  f"`profile: {old}`; keep `name` only")
            data["name"] = old
            print(f"qdp: note: the study config key `profile: {old}` is now `name: {old}` (rename it)",
                  file=sys.stderr)
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ConfigError(f"unknown study config key(s): {', '.join(unknown)}")
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        study = cls(**values)
        for key in ("task_seeds", "task_seed_group", "task_set"):
            stray = sorted(set(getattr(study, key)) - set(study.tasks))
            if stray:
                raise ConfigError(f"{key} names task(s) not in `tasks`: {', '.join(stray)}")
        return study

    def steps_of(self, task: str) -> int:
        """Env steps per seed of a task: its `steps` entry, else its card's budget `budget`."""
        if task in self.steps:
            return int(self.steps[task])
        budgets = get_card(task).budgets
        if self.budget not in budgets:
            raise ConfigError(f"task card envs/{task}.yaml has no budget '{self.budget}'")
        return int(budgets[self.budget])

    def seeds_of(self, task: str) -> tuple[int, ...]:
        """The seeds a task runs: its `task_seeds` entry, else `seeds`."""
        return tuple(self.task_seeds.get(task, self.seeds))

    def seed_groups(self, task: str) -> list[tuple[int, ...]]:
        """A task's seeds in the groups that one training job trains together."""
        seeds, size = self.seeds_of(task), self.task_seed_group.get(task, self.seed_group)
        return [seeds[i : i + size] for i in range(0, len(seeds), size)]
