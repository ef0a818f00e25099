# Helpers shared by the rules: paths, budgets and seed groups, all derived from the config.
import re
from pathlib import Path

from qdp import expert_check, plugins
from qdp import runfiles as files
from qdp.aliases import ALIASES
from qdp.config import make_config
from qdp.errors import ConfigError
from qdp.tasks import get_card as load_task_card
from qdp.study.design import StudyConfig
from qdp.study.layout import (CROSS_TASK_FIGURES, FIGURE_KINDS, STUDY_TABLES, figure_plan, query_family,
                              seed_tag, train_rule)

STUDY = StudyConfig.from_dict(config)  # schema-validated, defaults filled; config/schema.yaml is the truth
STUDY_NAME = STUDY.name  # the study's name: results/<name>/, reports/<name>/, logs/<name>/
RESULTS = f"results/{STUDY_NAME}"
REPORTS = f"reports/{STUDY_NAME}"
EXPERTS = STUDY.experts_dir
SEED_GROUPS = {}  # seed group -> the tasks that train it (task_seeds may give tasks different seeds)
for _task in STUDY.tasks:
    for _group in STUDY.seed_groups(_task):
        SEED_GROUPS.setdefault(_group, []).append(_task)
MATCHED = [m for m in STUDY.methods if "match_advice" in STUDY.variants.get(m, {})]  # budget-matched variants


def get_card(task):
    """The validated task card (qdp.tasks), or the error naming the unknown task and the known ones."""
    try:
        return load_task_card(task)
    except ConfigError as err:
        raise ValueError(f"config: {err}") from None


def get_steps(task):
    """Env steps per seed for a task (StudyConfig.steps_of: config `steps`, else the card's budget)."""
    return STUDY.steps_of(task)


def get_base_method(method):
    """The qdp method id behind a study method (StudyConfig.base_method)."""
    return STUDY.base_method(method)


def get_method_sets(method, task=None):
    """The --set overrides of a study method on a task (StudyConfig.method_sets: `set`, `task_set`, the variant's
    `set`, its `task_set`)."""
    return STUDY.method_sets(method, task)


def get_method_config(method, task=None):
    """The fully resolved qdp RunConfig of a study method (StudyConfig.run_config: a typo'd key fails here, before
    any job)."""
    try:
        return STUDY.run_config(method, task)
    except ConfigError as err:
        raise ValueError(str(err)) from None


def get_return_gate(task, method):
    """I_R of a study method on a task: its advice.return_gate, else the task card's."""
    gate = get_method_config(method, task).advice.return_gate
    return get_card(task).return_gate if gate is None else gate


def get_set_args(wildcards):
    """The method's overrides on the job's task as `--set` arguments."""
    items = [f"{k}={v}" for k, v in get_method_sets(getattr(wildcards, "method", None),
                                                     getattr(wildcards, "task", None)).items()]
    return ("--set " + " ".join(items)) if items else ""


def get_advisor_file(method):
    """Which file under experts/<task>/ a method's advisor reads (None when it takes no advice or reads none, like
    a plugin advisor with its own file), from the method's delta and the advisor's registration (qdp.plugins)."""
    advice = get_method_config(method).advice
    return None if advice.query_rule == "never" else plugins.get("advisor", advice.advisor).expert_file


def get_advisor_input(wildcards):
    """The expert file a training job reads ([] for td3)."""
    name = get_advisor_file(wildcards.method)
    return [] if name is None else f"{EXPERTS}/{wildcards.task}/{name}"


def get_run_logs(task, methods=None, name=files.EPISODES):
    """Every per-seed log of a task, method-major."""
    methods = methods or STUDY.methods
    return [f"{RESULTS}/{task}/{m}/seed{s}/{name}" for m in methods for s in STUDY.seeds_of(task)]


def get_matched_input(wildcards):
    """The advice setting a budget-matched variant trains with ([] for every other method)."""
    return [f"{RESULTS}/{wildcards.task}/{wildcards.method}/matched_advice.sets"] if wildcards.method in MATCHED else []


def get_report_figures():
    """Every figure the report shows: per task and kind, then the cross-task ones."""
    figures = [f"{REPORTS}/figures/{t}_{k}.png" for t in STUDY.tasks for k in FIGURE_KINDS]
    return figures + [f"{REPORTS}/figures/{name}.png" for name in CROSS_TASK_FIGURES]


def get_report_tables():
    """Every table the report shows."""
    return [f"{REPORTS}/tables/{name}.csv" for name in STUDY_TABLES]


def get_all_outputs():
    """Every figure and table the report lists, and the report."""
    return get_report_figures() + get_report_tables() + [f"{REPORTS}/index.html"]


EXPERT_FILES = ("expert.pt", "subexpert.pt", "expert.json")


def refuse_partial_experts(wildcards):
    """No input; refuses to plan a pretraining that would delete a task's existing expert files because another of
    them is missing (Snakemake removes a job's old outputs before it runs: a lost subexpert.pt would cost the expert,
    5.4 h of training on Walker2d). Only a task with none of the files, or all of them (--forcerun), is pretrained."""
    folder = Path(EXPERTS) / wildcards.task
    present = [name for name in EXPERT_FILES if (folder / name).exists()]
    missing = [name for name in EXPERT_FILES if name not in present]
    if present and missing:
        raise ValueError(
            f"{folder}: {', '.join(missing)} missing while {', '.join(present)} exist; pretraining would delete and "
            f"retrain them all. Restore the missing file (git checkout -- {' '.join(str(folder / m) for m in missing)}),"
            f" or remove {', '.join(present)} yourself to retrain the task's experts on purpose")
    return []


# check the config's tasks and methods before any job is scheduled
for _task in STUDY.tasks:
    get_card(_task)
METHODS = plugins.methods()  # the registered methods' deltas (a plugin's, from its entry point, included)
_DEFINING = sorted({key for delta in METHODS.values() for key in delta} | {"method"})  # what makes a method itself
_STUDY_SETS = [("set", STUDY.set)] + [(f"task_set.{t}", s) for t, s in STUDY.task_set.items()]
_VARIANT_TASK_SETS = [(f"variants.{n}.task_set.{t}", n, t, s) for n, v in STUDY.variants.items()
                      for t, s in v.get("task_set", {}).items()]
_REFUSED = [(f"`{w}`", s, "which changes what every method is (the methods differ in " + ", ".join(_DEFINING) + "); "
             "give it in a variant's own `set` instead") for w, s in _STUDY_SETS]
_REFUSED += [(f"`{w}`", s, f"which would make '{n}' another method on {t}; give it in the variant's `set`, or make "
              "another variant") for w, n, t, s in _VARIANT_TASK_SETS]  # a variant is the same method on every task
for _where, _sets, _why in _REFUSED:
    for _key in sorted({ALIASES.get(k, k) for k in _sets} & set(_DEFINING)):  # (a key by its old name too)
        raise ValueError(f"config: {_where} gives {_key}, {_why}")
# what every train job passes to `qdp train` as its own flag (a --set of it would fail every job at its start)
_FLAGS = {"task": "the study's `tasks`", "seeds": "the study's `seeds` / `task_seeds`",
          "total_steps": "the study's `steps` (per task)", "device": "`qdp train --device` (not a study key)"}
_ALL_SETS = _STUDY_SETS + [(w, s) for w, _, _, s in _VARIANT_TASK_SETS]
_ALL_SETS += [(f"variants.{n}.set", v.get("set", {})) for n, v in STUDY.variants.items()]
for _where, _sets in _ALL_SETS:
    for _key in sorted(set(_sets) & set(_FLAGS)):
        raise ValueError(f"config: `{_where}` gives {_key}, which every job takes from {_FLAGS[_key]}; give it "
                         "there (as a --set key it would fail every job at its start)")
for _method in STUDY.methods:
    if _method not in METHODS and _method not in STUDY.variants:
        raise ValueError(f"config lists unknown method '{_method}'; known: {', '.join(METHODS)} and variants")
    for _task in STUDY.tasks:
        get_method_config(_method, _task)
# an advisor's pretrained file that its record flags (near-random expert, sub-optimal expert = expert) is refused
# here, in one line, unless the method's config sets advice.expert_check false (qdp.expert_check)
for _method in STUDY.methods:
    for _task in STUDY.tasks:
        _config = get_method_config(_method, _task)
        _file = get_advisor_file(_method)
        if _file is None or not _config.advice.expert_check:
            continue
        _found = expert_check.check_file(Path(EXPERTS) / _task / _file, _config.advice.advisor,
                                         get_card(_task).expert_target)
        if _found:
            raise ValueError(expert_check.refusal(_found, f"{_task}/{_method}: {EXPERTS}/{_task}/{_file}",
                                                  f"set: {{advice.expert_check: false}} in the study config (or "
                                                  f"the variant's)"))
for _method in MATCHED:
    _target = STUDY.variants[_method]["match_advice"]
    if _target not in STUDY.methods or _target in MATCHED:
        raise ValueError(f"variant '{_method}': match_advice '{_target}' must be another (unmatched) method of the study")
    if "bernoulli" != get_method_config(_method).advice.query_rule:  # (this order: snakemake --lint takes a line
        # with the word, a space and later a colon for a rule beside the functions)
        raise ValueError(f"variant '{_method}': match_advice needs a method with the bernoulli rule (phrl)")
FAMILIES = {m: query_family(get_method_config(m).advice.query_rule, get_method_config(m).advice.advisor)
            for m in STUDY.methods}  # the frontier's curves, and the small multiples' groups
PLAN = figure_plan(STUDY.methods, FAMILIES, {m: STUDY.variants[m]["match_advice"] for m in MATCHED})  # lines, panels


wildcard_constraints:
    task="|".join(map(re.escape, STUDY.tasks)),
    method="|".join(map(re.escape, STUDY.methods)),
