# Helpers shared by the rules: paths, budgets and seed groups, all derived from the config.
import re

import yaml
from pathlib import Path

from qdp.config import METHODS, ConfigError, make_config
from qdp.study_config import StudyConfig

STUDY = StudyConfig.from_dict(config)  # schema-validated, defaults filled; config/schema.yaml is the truth
PROFILE = STUDY.profile
RESULTS = f"results/{PROFILE}"
REPORTS = f"reports/{PROFILE}"
EXPERTS = STUDY.experts_dir
SEEDS = list(STUDY.seeds)
GROUP = STUDY.seed_group
SEED_GROUPS = [SEEDS[i : i + GROUP] for i in range(0, len(SEEDS), GROUP)]
FIGURE_KINDS = ["reward", "reward_steps", "success", "suggestions", "return_vs_advice"]
STUDY_TABLES = ["summary", "per_seed", "aggregates", "probability_of_improvement", "human_cost", "claims",
                "sample_efficiency"]


def get_card(task):
    """The task card as a dict (validated again by qdp when a job runs)."""
    path = Path("envs") / f"{task}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in Path("envs").glob("*.yaml")))
        raise ValueError(f"config lists unknown task '{task}'; known tasks: {known}")
    return yaml.safe_load(path.read_text())




def get_steps(task):
    """Env steps per seed for a task: config `steps`, else the card's budget for this profile."""
    if task in STUDY.steps:
        return STUDY.steps[task]
    budgets = get_card(task).get("budgets", {})
    if STUDY.budget not in budgets:
        raise ValueError(f"task card envs/{task}.yaml has no budget '{STUDY.budget}'")
    return budgets[STUDY.budget]


def get_base_method(method):
    """The qdp method id behind a study method (itself, or a variant's `method`)."""
    return STUDY.variants[method]["method"] if method in STUDY.variants else method


def get_method_sets(method):
    """The --set overrides of a study method: the study's `set`, then the variant's own."""
    return {**STUDY.set, **STUDY.variants.get(method, {}).get("set", {})}


def get_method_config(method):
    """The fully resolved qdp RunConfig of a study method (a typo'd key fails here, before any job)."""
    try:
        return make_config({"method": get_base_method(method), **get_method_sets(method)})
    except ConfigError as err:
        raise ValueError(f"config: method '{method}': {err}") from None


def get_set_args(wildcards):
    """The method's overrides as `--set` arguments."""
    items = [f"{k}={v}" for k, v in get_method_sets(getattr(wildcards, "method", None)).items()]
    return ("--set " + " ".join(items)) if items else ""


def get_advisor_file(method):
    """Which expert file a method's advisor reads (None when it takes no advice), from qdp's method deltas."""
    advice = get_method_config(method).advice
    return None if advice.gate == "never" else f"{advice.advisor}.pt"


def get_advisor_input(wildcards):
    """The expert file a training job reads ([] for td3)."""
    name = get_advisor_file(wildcards.method)
    return [] if name is None else f"{EXPERTS}/{wildcards.task}/{name}"


def get_run_logs(task, methods=None, name="episodes.csv"):
    """Every per-seed log of a task."""
    methods = methods or STUDY.methods
    return [f"{RESULTS}/{task}/{m}/seed{s}/{name}" for m in methods for s in SEEDS]


def get_all_outputs():
    """Every figure and table the report lists."""
    figures = [f"{REPORTS}/figures/{t}_{k}.png" for t in STUDY.tasks for k in FIGURE_KINDS]
    figures += [f"{REPORTS}/figures/{name}.png" for name in ("performance_profile", "sample_efficiency")]
    tables = [f"{REPORTS}/tables/{name}.csv" for name in STUDY_TABLES]
    return figures + tables + [f"{REPORTS}/index.html"]


# check the config's tasks and methods before any job is scheduled
for _task in STUDY.tasks:
    get_card(_task)
for _method in STUDY.methods:
    if _method not in METHODS and _method not in STUDY.variants:
        raise ValueError(f"config lists unknown method '{_method}'; known: {', '.join(METHODS)} and variants")
    get_method_config(_method)


wildcard_constraints:
    task="|".join(map(re.escape, STUDY.tasks)),
    method="|".join(map(re.escape, STUDY.methods)),
