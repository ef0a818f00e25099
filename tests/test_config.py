"""Config resolution: method deltas, --set parsing, and the errors that name the key."""

import pytest

from qdp.config import make_config
from qdp.errors import ConfigError
from qdp.overrides import parse_sets


def test_methods_are_deltas_over_one_default():
    td3 = make_config({"method": "td3"})
    qdp = make_config({"method": "qdp-hrl"})
    sub = make_config({"method": "qdp-subhrl"})
    phrl = make_config({"method": "phrl"})
    assert td3.advice.query_rule == "never" and not td3.advice.advantage_loss
    assert phrl.advice.query_rule == "bernoulli" and not phrl.advice.advantage_loss
    assert qdp.advice.query_rule == "qdp" and qdp.advice.advantage_loss and qdp.advice.advisor == "expert"
    assert sub.advice.advisor == "subexpert" and sub.td3 == qdp.td3
    assert sub.advice.__class__(**{**qdp.advice.__dict__, "advisor": "subexpert"}) == sub.advice


def test_set_values_are_typed():
    c = make_config(parse_sets(["advice.queue_prefill=10", "td3.tau=0.01", "advice.advantage_clamp=none",
                                "advice.disagreement_abs=true"]))
    assert c.advice.queue_prefill == 10 and c.td3.tau == 0.01 and c.advice.advantage_clamp is None
    assert c.advice.disagreement_abs is True


@pytest.mark.parametrize("sets, message", [
    ({"advice.queue_prefil": "3"}, "unknown config key 'advice.queue_prefil'"),
    ({"queue_prefill": "3"}, "did you mean 'advice.queue_prefill'"),
    ({"td3.batch_size": "big"}, "'td3.batch_size' expects int"),
    ({"td3.batch_size": "2.5"}, "'td3.batch_size' expects int"),
    ({"advice.query_rule": "sometimes"}, "'advice.query_rule' must be one of"),
    ({"method": "qdp"}, "unknown method 'qdp'"),
    ({"advice.queue_prefill": "20"}, "'advice.queue_prefill' must be in"),
    ({"td3.actor_lr": "-1e-4"}, "'td3.actor_lr' must be > 0"),
    ({"td3.critic_lr": "0"}, "'td3.critic_lr' must be > 0"),
    ({"td3.hidden": "0"}, "'td3.hidden' must be > 0"),
    ({"td3.buffer_size": "0"}, "'td3.buffer_size' must be > 0"),
    ({"threads": "-1"}, "'threads' must be >= 0"),
    ({"advice.advantage_clamp": "0"}, "'advice.advantage_clamp' must be > 0 or none"),
    ({"td3.exploration_decay": "1.5"}, "'td3.exploration_decay' must be in"),
    ({"device": "foo"}, "device 'foo' is not a torch device"),
    ({"device": "cuda:7"}, "device 'cuda:7'"),
])
def test_bad_values_name_the_key(sets, message):
    with pytest.raises(ConfigError, match=message):
        make_config(sets)


def test_malformed_set_item():
    with pytest.raises(ConfigError, match="key=value"):
        parse_sets(["advice.queue_prefill"])


def test_every_run_config_key_is_documented():
    from qdp.config import RunConfig, field_docs, flat_keys

    docs = field_docs(RunConfig)
    assert set(flat_keys()) <= set(docs) and all(docs[k].strip() for k in flat_keys())


def test_config_differences_leave_out_execution_keys():
    from qdp.config import to_dict
    from qdp.engine.checkpoint import config_differences

    ours = to_dict(make_config({"td3.compile": True, "threads": 2, "td3.gamma": 0.9}))
    saved = to_dict(make_config({}))
    del saved["td3"]["compile"]  # a checkpoint written before the key existed
    assert config_differences(saved, ours) == ["td3.gamma"]
    # a key the checkpoint lacks (added since) is no difference while ours holds its default, which computes
    # what the code before the key did; with another value it is one
    del saved["td3"]["hidden"]
    assert config_differences(saved, ours) == ["td3.gamma"]
    assert config_differences(saved, to_dict(make_config({"td3.hidden": 64, "td3.gamma": 0.9}))) == [
        "td3.gamma", "td3.hidden"]
    del saved["td3"]["gamma"]
    assert config_differences(saved, ours) == ["td3.gamma"]


def test_the_memory_estimate_by_hand():
    """B: 1000 steps x (2 obs + act + reward + terminated) floats; B_h adds (obs + act + mask) with the advantage loss;
    the nets 5 copies (parameters, targets, two Adam moments, gradients) of actor + twin critics; 2 seeds."""
    from qdp.validation import check_run, memory_parts

    td3 = make_config({"method": "td3", "seeds": (0, 1), "total_steps": 1000, "td3.hidden": 2})
    parts = memory_parts(td3, obs_dim=3, act_dim=1)
    assert parts["td3.buffer_size"] == 4 * 2 * 1000 * (2 * 3 + 1 + 2)
    actor = 3 * 2 + 2 * 2 + 2 * 1 + 2 * 2 + 1
    critic = 2 * ((3 + 1) * 2 + 2 * 2 + 2 + 2 * 2 + 1)
    assert parts["td3.hidden"] == 4 * 2 * (actor + critic) * 5
    qdp = make_config({"method": "qdp-hrl", "seeds": (0, 1), "total_steps": 1000, "td3.hidden": 2})
    assert memory_parts(qdp, 3, 1)["td3.buffer_size"] == 4 * 2 * 1000 * (2 * 3 + 1 + 2 + 3 + 1 + 1)
    with pytest.raises(ConfigError, match=r"needs about .* GiB .* from 'td3.buffer_size'"):
        check_run(td3, 3, 1, episode_steps=200, memory_bytes=50_000)
    check_run(td3, 3, 1, episode_steps=200, memory_bytes=10**9)
