"""The study configuration (config/*.yaml) as a frozen dataclass. config/schema.yaml is the one home of every key's
meaning and default: the fields take their defaults from it (`qdp keys`-style descriptions are there too), and
`tests/test_study_config.py` asserts that the two name the same keys.
"""

from __future__ import annotations

import copy
import sys
from dataclasses import dataclass, field, fields

import yaml

from qdp.config import RunConfig, make_config
from qdp.errors import ConfigError
from qdp.files import ROOT
from qdp.tasks import get_card

SCHEMA = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
"""config/schema.yaml: each study key's type, description and default."""


def _default(key: str):
    """The schema's default of `key` (lists as tuples, as the dataclass holds them; dicts as fresh copies)."""
    value = SCHEMA["properties"][key]["default"]
    return tuple(value) if isinstance(value, list) else copy.deepcopy(value)


@dataclass(frozen=True)
class StudyConfig:
    """What a study runs: tasks, methods, seeds and budgets (not threads or resources: Snakemake's profiles/).
    Each field's meaning is its `description` in config/schema.yaml."""

    name: str = _default("name")
    tasks: tuple[str, ...] = _default("tasks")
    methods: tuple[str, ...] = _default("methods")
    seeds: tuple[int, ...] = _default("seeds")
    task_seeds: dict = field(default_factory=lambda: _default("task_seeds"))
    seed_group: int = _default("seed_group")
    task_seed_group: dict = field(default_factory=lambda: _default("task_seed_group"))
    budget: str = _default("budget")
    steps: dict = field(default_factory=lambda: _default("steps"))
    eval_every: int = _default("eval_every")
    eval_episodes: int = _default("eval_episodes")
    checkpoint_every: int = _default("checkpoint_every")
    experts_dir: str = _default("experts_dir")
    pretrain_steps: dict = field(default_factory=lambda: _default("pretrain_steps"))
    pretrain_seeds: tuple[int, ...] = _default("pretrain_seeds")
    set: dict = field(default_factory=lambda: _default("set"))
    task_set: dict = field(default_factory=lambda: _default("task_set"))
    variants: dict = field(default_factory=lambda: _default("variants"))
    title: str = _default("title")
    extensions: str = _default("extensions")
    claims: str = _default("claims")
    follow_ups: dict = field(default_factory=lambda: _default("follow_ups"))
    preregistration: dict = field(default_factory=lambda: _default("preregistration"))
    smoothing_window: int = _default("smoothing_window")
    random_episodes: int = _default("random_episodes")
    bootstrap_reps: int = _default("bootstrap_reps")
    bootstrap_seed: int = _default("bootstrap_seed")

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
        groups = {"seed_group": study.seed_group}
        groups |= {f"task_seed_group.{task}": size for task, size in study.task_seed_group.items()}
        for key, size in groups.items():
            if not isinstance(size, int) or isinstance(size, bool) or size < 1:
                raise ConfigError(f"study config key '{key}' must be an integer >= 1 (seeds per job), got {size!r}")
        per_task = {key: getattr(study, key) for key in ("task_seeds", "task_seed_group", "task_set")}
        per_task |= {f"variants.{name}.task_set": variant.get("task_set", {})
                     for name, variant in study.variants.items()}
        for key, entries in per_task.items():
            stray = sorted(set(entries) - set(study.tasks))
            if stray:
                raise ConfigError(f"{key} names task(s) not in `tasks`: {', '.join(stray)}")
        own = sorted(ref for refs in study.follow_ups.values() for ref in refs if ref.split("/")[0] == study.name)
        if own:
            raise ConfigError(f"follow_ups name this study ({study.name}) itself: {', '.join(own)}; a follow-up is a "
                              f"later study's claim (<study>/<claim id>)")
        return study

    def follow_up_tables(self) -> list[str]:
        """The claims tables of the studies in `follow_ups` (reports/<study>/tables/claims.csv), each once."""
        studies = dict.fromkeys(ref.split("/")[0] for refs in self.follow_ups.values() for ref in refs)
        return [f"reports/{name}/tables/claims.csv" for name in studies]

    def base_method(self, method: str) -> str:
        """The qdp method id behind a study method: itself, or its variant's `method`."""
        return self.variants[method]["method"] if method in self.variants else method

    def run_config(self, method: str, task: str | None = None) -> RunConfig:
        """The fully resolved RunConfig of a study method on a task (its base method under `method_sets`); a typo'd
        key is a ConfigError naming the method and task."""
        try:
            return make_config({"method": self.base_method(method), **self.method_sets(method, task)})
        except ConfigError as err:
            where = f" on task '{task}'" if task else ""
            raise ConfigError(f"config: method '{method}'{where}: {err}") from None

    def method_sets(self, method: str, task: str | None = None) -> dict:
        """The --set overrides of a study method on a task, a later one winning: the study's `set`, the task's
        `task_set`, a variant's `set`, then the variant's `task_set` entry for the task (a budget per task)."""
        variant = self.variants.get(method, {})
        return {**self.set, **self.task_set.get(task, {}), **variant.get("set", {}),
                **variant.get("task_set", {}).get(task, {})}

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
