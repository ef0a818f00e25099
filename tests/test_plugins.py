"""Plugins: a rule, an advisor and a method from outside `qdp/` (the example package examples/qdp-aim, installed by
`make install`, and rules registered in the test), through `qdp train`, `qdp keys`, the Python API and the DAG."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch
from test_workflow import dry_run, scheduled_jobs

import qdp
from conftest import TINY, full_and_resumed
from qdp import plugins
from qdp.cli import main
from qdp.config import make_config, to_dict
from qdp.engine.advice.rules import QueryRule
from qdp.engine.train import Trainer
from qdp.errors import ConfigError
from qdp.study.layout import train_rule
from qdp.tasks import get_card

INSTALLED = "pip install -e examples/qdp-aim (make install does it)"


def test_the_example_package_registers_its_parts_through_entry_points_alone():
    rules, advisors, methods = plugins.parts("rule"), plugins.parts("advisor"), plugins.parts("method")
    assert "aim" in rules and "sb3" in advisors and "aim-hrl" in methods, INSTALLED
    assert rules["aim"].origin.startswith("entry point aim = qdp_aim.rule:AIMRule")
    assert methods["aim-hrl"].label == "AIM-HRL" and methods["aim-hrl"].target["advice.query_rule"] == "aim"
    sources = " ".join(p.read_text() for p in Path(qdp.__file__).parent.rglob("*.py"))
    assert "qdp_aim" not in sources and "examples" not in sources  # qdp imports none of it


def test_built_in_rules_and_advisors_are_registered_parts_like_a_plugins():
    for name in ("qdp", "bernoulli", "always", "novelty", "risk", "hysteresis"):
        part = plugins.get("rule", name)
        assert part.origin == "qdp" and issubclass(part.load(), QueryRule)
    for name in ("expert", "subexpert", "human", "replay", "clone"):
        assert hasattr(plugins.get("advisor", name).load(), "create")
    assert plugins.get("advisor", "expert").expert_file == "expert.pt"
    assert plugins.get("advisor", "sb3").expert_file is None


def test_keys_lists_a_plugins_settings_and_parts(capsys):
    assert main(["keys"]) == 0
    out = capsys.readouterr().out
    assert "plugin.aim.delta" in out and "plugin.sb3.path" in out
    assert "aim-hrl" in out and "entry point aim = qdp_aim.rule:AIMRule" in out


def test_plugin_settings_are_typed_defaulted_recorded_and_checked_like_built_in_keys():
    config = make_config({"method": "aim-hrl", "plugin.aim.delta": "0.2"})
    assert config.advice.query_rule == "aim" and config.plugin["aim"]["delta"] == 0.2
    assert config.plugin["aim"]["window"] == 1000  # every setting recorded, the defaults too
    assert to_dict(config)["plugin"]["aim"]["return_gate"] is True
    assert "plugin" not in to_dict(make_config({"method": "qdp-hrl"}))  # records without plugins read as before
    for sets, message in (({"plugin.aim.delta": "2"}, r"'plugin\.aim\.delta' must be in \[0\.0001, 1\.0\]"),
                          ({"plugin.aim.delta": "often"}, r"'plugin\.aim\.delta' expects float"),
                          ({"plugin.aim.deltaa": "0.1"}, r"unknown config key 'plugin\.aim\.deltaa'; aim's settings"),
                          ({"plugin.aim.delta": "nan"}, "finite number")):
        with pytest.raises(ConfigError, match=message):
            make_config({"method": "aim-hrl", **sets})
    with pytest.raises(ConfigError, match="this run uses no part 'aim'"):
        make_config({"method": "qdp-hrl", "plugin.aim.delta": 0.1})
    with pytest.raises(ConfigError, match="'advice.query_rule' must be one of never, qdp.*aim"):
        make_config({"method": "qdp-hrl", "advice.query_rule": "aimm"})


class Recorder(QueryRule):
    """A test rule: asks every 3rd step, remembers what it saw, logs a count, keeps a counter in its state."""

    settings = {"every": plugins.Setting(3, "ask every this many steps", minimum=1)}
    state = ("calls",)
    logs = ("seen",)
    seen_inputs: list = []

    def __init__(self, context):
        super().__init__(context)
        self.calls = torch.zeros(context.E, dtype=torch.long)

    def ask(self, inputs):
        Recorder.seen_inputs.append((inputs.action.clone(), inputs.actor_action.clone(), inputs.step))
        self.calls += 1
        self.log("seen", torch.ones(self.context.E))
        return self.calls % self.context.settings.every == 0


def test_a_rule_registered_in_process_runs_sees_the_actors_own_action_and_logs(tmp_path, policy_file):
    qdp.register_rule("every_k", Recorder, replace=True)
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "advice.query_rule": "every_k",
                          "plugin.every_k.every": 2, "seeds": (0, 1), "total_steps": 400, **TINY})
    Recorder.seen_inputs.clear()
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", expert=policy_file("pendulum"))
    trainer.run()
    trainer.close()
    action, own, step = Recorder.seen_inputs[-1]
    assert step == 400 and not torch.equal(action, own)  # the proposal has the exploration noise, the actor's not
    assert (action - own).abs().max() < 1.0
    table = pd.read_csv(tmp_path / "run" / "seed0" / "episodes.csv")
    assert (table["seen_mean"] == 1.0).all() and table["disagreement_mean"].isna().all()
    assert table["queries"].tolist() == [100, 100]  # every 2nd of 200 steps


def test_a_killed_run_with_the_plugin_rule_resumes_bit_for_bit(tmp_path, policy_file):
    config = make_config({"task": "pendulum", "method": "aim-hrl", "seeds": (0, 1), "total_steps": 1000,
                          "plugin.aim.window": 50, "plugin.aim.batch": 8, **TINY})
    full, cut = full_and_resumed(tmp_path, config, get_card("pendulum"), stop=500, expert=policy_file("pendulum"))
    for seed in (0, 1):
        a = pd.read_csv(full / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        b = pd.read_csv(cut / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        pd.testing.assert_frame_equal(a, b)
        assert a["advice"].sum() > 0 and "proxy_q_mean" in a
        first, second = (torch.load(d / f"seed{seed}" / "final.pt", weights_only=False) for d in (full, cut))
        assert same(first, second)


def same(a, b) -> bool:
    """Equal nested dicts/lists of tensors and plain values, bit for bit."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, torch.Tensor):
        return isinstance(b, torch.Tensor) and torch.equal(a, b)
    return a == b


def test_the_python_api_trains_and_reads_a_plugin_method(tmp_path, policy_file):
    runs = qdp.train("pendulum", "aim-hrl", out=tmp_path / "aim", seeds=(3,), total_steps=400,
                     settings={**TINY, "plugin.aim.delta": 0.5}, expert=policy_file("pendulum"))
    assert set(runs.episodes["method"]) == {"aim-hrl"} and set(runs.episodes["seed"]) == {3}
    assert runs.configs[str(tmp_path / "aim" / "seed3")]["plugin"]["aim"]["delta"] == 0.5
    again = qdp.train("pendulum", "aim-hrl", out=tmp_path / "aim", seeds=(3,), total_steps=400,
                      settings={**TINY, "plugin.aim.delta": 0.5}, expert=policy_file("pendulum"), quiet=True)
    pd.testing.assert_frame_equal(runs.episodes, again.episodes)  # completed: read back, not trained again
    with pytest.raises(ConfigError, match=r"differs in: plugin\.aim\.delta"):
        qdp.train("pendulum", "aim-hrl", out=tmp_path / "aim", seeds=(3,), total_steps=400,
                  settings={**TINY, "plugin.aim.delta": 0.4}, expert=policy_file("pendulum"))


@pytest.mark.skipif(importlib.util.find_spec("stable_baselines3") is None, reason="stable-baselines3 not installed")
def test_an_sb3_policy_file_advises_through_the_plugin_advisor(tmp_path):
    from stable_baselines3 import TD3

    from qdp.tasks import make_env

    card = get_card("pendulum")
    model = TD3("MlpPolicy", make_env(card), policy_kwargs={"net_arch": [16, 16]}, learning_starts=50, seed=0,
                device="cpu")
    model.learn(150)  # trained here, no download
    model.save(tmp_path / "sb3_pendulum.zip")
    out = tmp_path / "run"
    code = main(["train", "--task", "pendulum", "--method", "phrl", "--seeds", "0", "--total-steps", "300", "--out",
                 str(out), "--set", *[f"{k}={v}" for k, v in TINY.items()], "advice.advisor=sb3",
                 f"plugin.sb3.path={tmp_path / 'sb3_pendulum.zip'}", "advice.bernoulli_p=1.0"])
    assert code == 0
    record = json.loads((out / "seed0" / "config.json").read_text())
    assert record["config"]["plugin"]["sb3"]["path"].endswith("sb3_pendulum.zip")
    # every step was advised by the SB3 policy: the executed actions are its deterministic actions
    from qdp_aim.advisor import SB3Advisor

    from qdp.engine.advice.backends import AdvisorContext

    config = make_config({"method": "phrl", "advice.advisor": "sb3"})
    context = AdvisorContext("sb3", config.advice, plugins.settings_view({"path": str(tmp_path / "sb3_pendulum.zip"),
                                                                          "algorithm": "TD3"}),
                             card, 3, 1, (0,), torch.device("cpu"))
    policy = SB3Advisor.create(context)
    obs = torch.tensor([[1.0, 0.0, 0.5], [0.0, 1.0, -2.0]])
    expected = model.predict(obs.numpy(), deterministic=True)[0]  # in the env's [-1, 1] (make_env rescales)
    assert torch.allclose(policy(obs), torch.as_tensor(expected), atol=1e-6)
    with pytest.raises(ConfigError, match="no model file"):
        SB3Advisor.create(AdvisorContext("sb3", config.advice, plugins.settings_view({"path": "", "algorithm": "TD3"}),
                                         card, 3, 1, (0,), torch.device("cpu")))


def test_the_dag_plans_a_study_of_the_plugin_method_with_no_expert_for_the_sb3_advisor(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text("name: plugin_dry_run\ntasks: [pendulum, lunarlander]\nmethods: [td3, aim-hrl, sb3-phrl]\n"
                     "seeds: [0]\nbudget: ci\n"
                     "variants:\n  sb3-phrl:\n    method: phrl\n"
                     "    set: {advice.advisor: sb3, plugin.sb3.path: m.zip}\n")
    result = dry_run(f"--configfile={study}", "reports/all")
    assert result.returncode == 0, result.text
    jobs = scheduled_jobs(result.text)
    assert jobs[train_rule((0,))] == 6 and "pretrain_expert" not in jobs  # 2 tasks x 3 methods; experts shipped
    bad = tmp_path / "bad.yaml"
    bad.write_text(study.read_text().replace("aim-hrl", "aim-hlr"))
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0 and "unknown method 'aim-hlr'" in result.text


def test_a_plugin_that_does_not_import_is_named_and_the_rest_still_works():
    part = plugins.Part("rule", "broken", "no_such_module:Rule", origin="a test")
    with pytest.raises(ConfigError, match="rule 'broken' \\(a test\\) points at no_such_module:Rule"):
        part.load()
    probe = subprocess.run([sys.executable, "-c", "import qdp.plugins as p; p.register_rule('x y', object)"],
                           capture_output=True, text=True)
    assert "must be a word without spaces" in probe.stderr


def test_the_rule_on_the_plugins_page_runs_as_written(tmp_path, policy_file):
    import re

    page = (Path(__file__).resolve().parent.parent / "docs" / "plugins.md").read_text()
    (block,) = [b for b in re.findall(r"```python\n(.*?)```", page, flags=re.S) if "class LowValue" in b]
    namespace = {}
    exec(compile(block, "docs/plugins.md", "exec"), namespace)
    qdp.register_rule("low_value", namespace["LowValue"], replace=True)
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "advice.query_rule": "low_value",
                          "plugin.low_value.level": 1e9, "seeds": (0,), "total_steps": 400, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", expert=policy_file("pendulum"))
    trainer.run()
    trainer.close()
    table = pd.read_csv(tmp_path / "run" / "seed0" / "episodes.csv")
    assert "value_mean" in table and table["queries"].sum() == 400  # every value is below 1e9: it always asks


def test_the_report_says_what_a_plugin_method_is():
    from qdp.study.answer import glossary

    words = glossary(["td3", "aim-hrl", "aim-delta20"], {"aim-delta20": {"method": "aim-hrl",
                                                                          "set": {"plugin.aim.delta": 0.2}}}, [])
    assert "<dt>AIM-HRL</dt><dd>TD3 that asks the expert by the rule &#x27;aim&#x27;: AIM (ICML 2025): ask where a " \
           "learned proxy" in words and "(registered by qdp-aim)" in words
    assert "AIM-HRL&#x27;s advice path; with plugin.aim.delta=0.2." in words


def test_a_method_registered_under_an_old_key_name_keeps_it_under_today_s(monkeypatch):
    monkeypatch.setitem(plugins._PARTS, "method", dict(plugins._PARTS["method"]))  # (registered for this test only)
    qdp.register_method("old-style", {"advice.gate": "bernoulli", "advice.advice_budget": 5})
    assert plugins.methods()["old-style"] == {"advice.query_rule": "bernoulli", "advice.advice_cap": 5}
    config = make_config({"method": "old-style"})
    assert config.advice.query_rule == "bernoulli" and config.advice.advice_cap == 5
