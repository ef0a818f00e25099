"""config/schema.yaml and qdp.study.design.StudyConfig describe the same keys with the same defaults."""

from dataclasses import MISSING, fields
from pathlib import Path

import pytest
import yaml

from qdp.errors import ConfigError
from qdp.study.claims import load_claims
from qdp.study.design import StudyConfig

ROOT = Path(__file__).resolve().parent.parent
SCHEMA = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())


def _default(f):
    value = f.default if f.default is not MISSING else f.default_factory()
    return list(value) if isinstance(value, tuple) else value


DEPRECATED = {"profile"}
"""Schema keys accepted under an old name (StudyConfig.from_dict renames them, with a notice)."""


def test_schema_and_dataclass_have_the_same_keys_and_defaults():
    """The dataclass takes its defaults from the schema; both must name the same keys, each described once there."""
    props = {k: v for k, v in SCHEMA["properties"].items() if k not in DEPRECATED}
    assert set(props) == {f.name for f in fields(StudyConfig)}
    for f in fields(StudyConfig):
        assert props[f.name]["default"] == _default(f) and props[f.name]["description"], f.name
    assert SCHEMA["additionalProperties"] is False
    a, b = StudyConfig(), StudyConfig()
    assert a.variants is not b.variants  # a mutable default is a fresh copy each time


PROFILES = sorted(path.stem for path in (ROOT / "config").glob("*.yaml") if path.stem != "schema")


def load(profile: str) -> StudyConfig:
    return StudyConfig.from_dict(yaml.safe_load((ROOT / "config" / f"{profile}.yaml").read_text()))


@pytest.mark.parametrize("profile", PROFILES)
def test_every_profile_loads_with_its_claims(profile):
    study = load(profile)
    assert study.tasks and study.seeds
    if not study.claims:
        return
    claims = load_claims(ROOT / study.claims)  # it exists and every claim is well formed
    if Path(study.claims).name != "paper_claims.yaml":  # a study's own claims (the paper's span every profile's):
        for claim in claims:  # each on a task and methods it runs, or it would be "not run in this profile"
            assert claim["task"] in study.tasks, (profile, claim["id"])
            assert {claim["method"], claim.get("versus", claim["method"])} <= set(study.methods), claim["id"]


def test_the_confirmations_run_seeds_no_other_pendulum_study_ran():
    # a pre-registered confirmation is judged on data not seen when it was designed (docs/replication.md)
    ran = {name: set(load(name).seeds_of("pendulum")) for name in PROFILES if "pendulum" in load(name).tasks}
    for confirmation in ("confirm", "confirm2"):
        others = set().union(*(seeds for name, seeds in ran.items() if name != confirmation))
        assert not ran[confirmation] & others, confirmation


def test_unknown_key_named():
    with pytest.raises(ConfigError, match="seedz"):
        StudyConfig.from_dict({"seedz": [1]})


def test_task_seeds_override_seeds_per_task_and_group_them():
    study = StudyConfig.from_dict({"tasks": ["pendulum", "walker2d"], "seeds": [0, 1, 2, 3, 4], "seed_group": 2,
                                   "task_seeds": {"walker2d": [0, 1, 2]}})
    assert study.seeds_of("pendulum") == (0, 1, 2, 3, 4) and study.seeds_of("walker2d") == (0, 1, 2)
    assert study.seed_groups("pendulum") == [(0, 1), (2, 3), (4,)]
    assert study.seed_groups("walker2d") == [(0, 1), (2,)]


def test_task_seed_group_overrides_the_group_size_per_task():
    # phase two of the replication: Walker2d's shipped job of seeds 0-2 stays one job, its new seeds 3-4 another
    study = StudyConfig.from_dict({"tasks": ["lunarlander", "walker2d"], "seeds": [0, 1, 2, 3, 4], "seed_group": 2,
                                   "task_seed_group": {"walker2d": 3}})
    assert study.seed_groups("walker2d") == [(0, 1, 2), (3, 4)]
    assert study.seed_groups("lunarlander") == [(0, 1), (2, 3), (4,)]


def test_task_seeds_for_a_task_not_studied_is_named():
    with pytest.raises(ConfigError, match="walker"):
        StudyConfig.from_dict({"tasks": ["pendulum"], "task_seeds": {"walker": [0]}})
    with pytest.raises(ConfigError, match="task_seed_group names task.*walker"):
        StudyConfig.from_dict({"tasks": ["pendulum"], "task_seed_group": {"walker": 2}})


def test_the_old_name_key_is_accepted_with_a_notice(capsys):
    assert StudyConfig.from_dict({"profile": "old", "tasks": ["pendulum"]}).name == "old"
    assert "`profile: old` is now `name: old`" in capsys.readouterr().err
    assert StudyConfig.from_dict({"profile": "old", "name": "default"}).name == "old"  # the schema's filled default
    with pytest.raises(ConfigError, match="both `name: new` and its old name `profile: old`"):
        StudyConfig.from_dict({"profile": "old", "name": "new"})


def test_method_sets_layer_study_task_variant_then_the_variants_task_entry():
    study = StudyConfig.from_dict({
        "tasks": ["pendulum", "lunarlander"], "set": {"td3.hidden": 64, "advice.advice_cap": 1},
        "task_set": {"lunarlander": {"td3.hidden": 32, "advice.advice_cap": 2}},
        "variants": {"cap": {"method": "qdp-hrl", "set": {"advice.advice_cap": 3},
                             "task_set": {"lunarlander": {"advice.advice_cap": 2400}}}}})
    assert study.method_sets("cap", "pendulum") == {"td3.hidden": 64, "advice.advice_cap": 3}
    assert study.method_sets("cap", "lunarlander") == {"td3.hidden": 32, "advice.advice_cap": 2400}
    assert study.method_sets("qdp-hrl", "lunarlander") == {"td3.hidden": 32, "advice.advice_cap": 2}
    assert study.method_sets("qdp-hrl") == {"td3.hidden": 64, "advice.advice_cap": 1}


def test_run_config_resolves_a_variant_on_its_base_method_and_names_a_typo_with_method_and_task():
    study = StudyConfig.from_dict({
        "tasks": ["pendulum", "lunarlander"],
        "variants": {"cap": {"method": "qdp-hrl", "task_set": {"lunarlander": {"advice.advice_cap": 2400}}},
                     "typo": {"method": "qdp-hrl", "task_set": {"lunarlander": {"advice.advice_budgt": 1}}}}})
    assert study.base_method("cap") == "qdp-hrl" and study.base_method("td3") == "td3"
    config = study.run_config("cap", "lunarlander")
    assert config.method == "qdp-hrl" and config.advice.advice_cap == 2400
    assert study.run_config("cap", "pendulum").advice.advice_cap is None
    assert study.run_config("typo", "pendulum").method == "qdp-hrl"  # the typo is on the other task only
    with pytest.raises(ConfigError, match=r"method 'typo' on task 'lunarlander'.*advice_budgt"):
        study.run_config("typo", "lunarlander")


def test_a_variants_task_set_for_a_task_not_studied_is_named():
    with pytest.raises(ConfigError, match=r"variants\.cap\.task_set names task.*lunarlander"):
        StudyConfig.from_dict({"tasks": ["pendulum"], "variants": {
            "cap": {"method": "qdp-hrl", "task_set": {"lunarlander": {"advice.advice_cap": 2400}}}}})


def test_follow_ups_name_later_studies_tables_once_and_never_the_study_itself():
    study = load("replication")
    assert study.follow_ups == {"pendulum_faster": ["confirm/pendulum_faster_confirm",
                                                    "confirm2/pendulum_faster_confirm2"]}
    assert study.follow_up_tables() == ["reports/confirm/tables/claims.csv", "reports/confirm2/tables/claims.csv"]
    assert all((ROOT / path).is_file() for path in study.follow_up_tables())  # shipped: a fresh clone builds it
    twice = StudyConfig.from_dict({"name": "r", "follow_ups": {"a": ["c/x"], "b": ["c/y"]}})
    assert twice.follow_up_tables() == ["reports/c/tables/claims.csv"]
    with pytest.raises(ConfigError, match="follow_ups name this study .r. itself: r/x"):
        StudyConfig.from_dict({"name": "r", "follow_ups": {"a": ["r/x"]}})


def test_a_preregistration_is_all_of_its_keys_or_none():
    import jsonschema

    schema = SCHEMA["properties"]["preregistration"]
    full = {"confirms": "replication/x", "fixed": "today", "commit": "abc", "hypothesis": "h", "test": "t",
            "seeds": "s"}
    for good in ({}, full):
        jsonschema.validate(good, schema)
    for bad in ({k: v for k, v in full.items() if k != "commit"}, full | {"when": "x"}, full | {"confirms": "x"}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


def test_the_default_config_sets_nothing_another_study_would_inherit_as_its_own_words():
    # the Snakefile loads config/config.yaml and merges each --configfile over it: a title or preregistration set
    # there would head every study that sets none (the replication's report was once titled as the default's)
    default = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    assert not {"title", "extensions", "preregistration", "follow_ups"} & set(default)
