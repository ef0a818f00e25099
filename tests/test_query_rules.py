"""The query-rule zoo (issue 30): each rule's ask mask by hand, under the return gate and the advice cap."""

import dataclasses

import numpy as np
import pytest
import torch
from test_advisors import Fixed

from qdp import plugins
from qdp.config import AdviceConfig, make_config
from qdp.engine.advice import gates
from qdp.engine.advice.pipeline import Advice, build_rule
from qdp.engine.rng import training_streams
from qdp.errors import ConfigError

CPU = torch.device("cpu")
INF = float("-inf")


class Critic:
    """Twin critics whose values are set by the test: q (E, 2) returned for every state."""

    def __init__(self):
        self.values = torch.zeros(2, 2)

    def q(self, obs, action):
        return self.values.unsqueeze(2).clone()


QUERY_RULES = tuple(plugins.parts("rule"))
"""Every registered rule (the built-in ones, and any plugin installed beside)."""
BUILT_IN = ("qdp", "bernoulli", "always", "novelty", "risk", "hysteresis")


def advice_for(rule, seeds=2, **extra):
    config = dataclasses.replace(AdviceConfig(), query_rule=rule, **{"queue_len": 2, **extra})
    streams = training_streams(tuple(range(seeds)), 1, 4, 16, CPU)
    query = build_rule(config, tuple(range(seeds)), 3, 1, 0.0, streams, CPU)
    return Advice(config, 0.0, seeds, query, Fixed([[0.5]] * seeds, (True,) * seeds), None, CPU)


def step(advice, critic, q):
    critic.values = torch.tensor(q, dtype=torch.float32)
    obs, agent = torch.zeros(len(q), 3), torch.zeros(len(q), 1)
    return advice.rule.ask(advice.inputs(obs, agent, critic)).tolist()


def test_the_window_threshold_by_hand():
    window = torch.tensor([[INF, INF, INF, INF], [1.0, 5.0, 3.0, 2.0], [INF, INF, 4.0, 7.0]])
    # filled 0: -inf (ask); filled 4, rate 0.25: k = round(0.25 x 5) = 1, the largest (5); filled 2: k = 1 -> 7
    assert gates.window_threshold(window, 0.25).tolist() == [INF, 5.0, 7.0]
    # rate 0.5: k = round(2.5) = 2 (round half to even) -> 3 (second largest); filled 2: k = round(1.5) = 2 -> 4
    assert gates.window_threshold(window, 0.5).tolist() == [INF, 3.0, 4.0]
    # rate 1: k = filled -> the smallest filled value
    assert gates.window_threshold(window, 1.0).tolist() == [INF, 1.0, 4.0]


def test_the_threshold_keeps_the_target_rate_on_a_stream():
    torch.manual_seed(0)
    window, asked = gates.empty_window(1, 500), 0
    scores = torch.rand(5000)
    for score in scores:
        asked += int(score > gates.window_threshold(window, 0.07))
        window = gates.push(window, score.view(1))
    assert asked / 5000 == pytest.approx(0.07, abs=0.012)


def test_hysteresis_starts_high_and_stops_low():
    start, stop = torch.tensor([5.0, 5.0, 5.0, 5.0]), torch.tensor([2.0, 2.0, 2.0, 2.0])
    asking = torch.tensor([False, False, True, True])
    score = torch.tensor([5.0, 5.5, 2.0, 1.9])  # not asking: 5 is not above 5; asking: 2 keeps it, 1.9 stops it
    r = torch.full((4,), float("nan"))
    assert gates.hysteresis_query(score, asking, start, stop, r, 0.0).tolist() == [False, True, True, False]
    closed = torch.tensor([1.0, 1.0, 1.0, 1.0])  # R_episode above I_R = 0: no asking at all
    assert gates.hysteresis_query(score, asking, start, stop, closed, 0.0).tolist() == [False] * 4


def test_always_asks_while_the_gate_is_open():
    advice, critic = advice_for("always"), Critic()
    assert step(advice, critic, [[0, 0], [0, 0]]) == [True, True]
    advice.r_episode[:] = [-1.0, 1.0]  # seed 1's R_episode reached I_R = 0
    advice.sync()
    assert step(advice, critic, [[0, 0], [0, 0]]) == [True, False]


def test_novelty_asks_in_the_top_rate_of_recent_disagreement():
    advice, critic = advice_for("novelty", target_rate=0.25, rule_window=4), Critic()
    # |Q1 - Q2| of seed 0: 1, 3, 2, 4, 2.5; seed 1: constant 1
    asks = [step(advice, critic, [[d, 0.0], [1.0, 0.0]]) for d in (1.0, 3.0, 2.0, 4.0, 2.5)]
    # seed 0: empty window asks; 3 > max{1}; 2 < 3; 4 > 3 (top 1 of 3: k = round(0.25 x 4) = 1); 2.5 < 4
    assert [a[0] for a in asks] == [True, True, False, True, False]
    assert [a[1] for a in asks] == [True, False, False, False, False]  # a tie never exceeds the threshold
    assert advice.rule.window[0].tolist() == [3.0, 2.0, 4.0, 2.5]  # the last rule_window scores, newest last
    assert torch.allclose(advice.rule.sums["disagreement"], torch.tensor([12.5, 5.0]))


def test_risk_asks_where_the_pessimistic_value_is_low():
    advice, critic = advice_for("risk", target_rate=0.25, rule_window=4), Critic()
    # min(Q1, Q2) of seed 0: 5, 1, 3, 0.5 -> risk scores -5, -1, -3, -0.5: asks where it is lowest so far
    asks = [step(advice, critic, [[q, q + 1.0], [0.0, 0.0]]) for q in (5.0, 1.0, 3.0, 0.5)]
    assert [a[0] for a in asks] == [True, True, False, True]
    assert torch.equal(advice.rule.window[0, -4:], torch.tensor([-5.0, -1.0, -3.0, -0.5]))


def test_hysteresis_rule_switches_less_often_than_novelty():
    sequence = [1.0, 9.0, 6.0, 6.5, 6.0, 1.0, 1.2]  # a burst of high disagreement, then quiet
    asks = {}
    for rule in ("novelty", "hysteresis"):
        advice, critic = advice_for(rule, seeds=1, target_rate=0.2, stop_rate=0.6, rule_window=5), Critic()
        asks[rule] = [step(advice, critic, [[d, 0.0]])[0] for d in sequence]
    # novelty: top 20% of what came before: 1 (empty), 9 > 1, 6 < 9, 6.5 < 9, 6 < 9, 1, 1.2 no
    assert asks["novelty"] == [True, True, False, False, False, False, False]
    # hysteresis keeps asking while the score stays in the top 60% of the window: 6 >= 1 (stop k = round(0.6 x 3) = 2
    # of {1, 9}: 1), 6.5 >= 6 (k = 2 of {1, 9, 6}: 6), 6 >= 6 (k = round(3) = 3 of {1, 9, 6, 6.5}: 6), then 1 < 6 stops
    assert asks["hysteresis"] == [True, True, True, True, True, False, False]


def test_every_rule_respects_the_advice_cap_and_the_gate():
    for rule in ("always", "novelty", "risk", "hysteresis", "qdp"):
        advice, critic = advice_for(rule, seeds=1, advice_cap=2), Critic()
        critic.values = torch.tensor([[3.0, 0.0]])
        executed = []
        for t in range(5):
            critic.values = torch.tensor([[3.0 + t, 0.0 - t]])  # growing disagreement, falling value: every rule asks
            executed.append(advice.act(torch.zeros(1, 3), torch.zeros(1, 1), critic, t + 1).item())
        assert executed[:2] == [0.5, 0.5] and executed[2:] == [0.0, 0.0, 0.0], rule  # two advised steps, then none
        advice.r_episode[:] = 1.0  # the return gate closes
        advice.sync()
        fresh, critic2 = advice_for(rule, seeds=1), Critic()
        fresh.r_episode[:] = 1.0
        fresh.sync()
        critic2.values = torch.tensor([[9.0, -9.0]])
        assert fresh.act(torch.zeros(1, 3), torch.zeros(1, 1), critic2, 1).item() == 0.0, rule


def test_a_rules_window_and_switch_survive_a_checkpoint():
    advice, critic = advice_for("hysteresis", seeds=2, rule_window=3), Critic()
    for d in (1.0, 5.0):
        step(advice, critic, [[d, 0.0], [0.0, d]])
    again = advice_for("hysteresis", seeds=2, rule_window=3)
    again.load_state_dict(advice.state_dict())
    assert torch.equal(again.rule.window, advice.rule.window) and torch.equal(again.rule.asking, advice.rule.asking)
    old = advice.state_dict()
    legacy = {**old, "queue": torch.tensor([[1.0, 2.0], [3.0, 4.0]]), "counters": {**old["counters"],
                                                                                  "dis_sum": torch.tensor([5.0, 6.0])}}
    del legacy["rule"]  # a checkpoint from before the zoo (qdp/bernoulli runs): Que and the sums at the top
    qdp = advice_for("qdp")
    qdp.load_state_dict(legacy)
    assert qdp.rule.queue.tolist() == [[1.0, 2.0], [3.0, 4.0]] and qdp.rule.sums["disagreement"].tolist() == [5, 6]


def test_each_rule_is_a_set_away_and_its_keys_are_checked():
    assert set(BUILT_IN) <= set(QUERY_RULES)
    for rule in QUERY_RULES:
        assert make_config({"method": "qdp-hrl", "advice.query_rule": rule}).advice.query_rule == rule
    with pytest.raises(ConfigError, match="advice.query_rule"):
        make_config({"method": "qdp-hrl", "advice.query_rule": "noveltyy"})
    for key, value in (("advice.target_rate", 0.0), ("advice.target_rate", 1.5), ("advice.rule_window", 0)):
        with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
            make_config({"method": "qdp-hrl", "advice.query_rule": "novelty", key: value})
    with pytest.raises(ConfigError, match="advice.stop_rate"):
        make_config({"method": "qdp-hrl", "advice.query_rule": "hysteresis", "advice.target_rate": 0.5,
                     "advice.stop_rate": 0.3})


def test_old_key_names_are_other_names_and_old_records_read_as_today():
    """`advice.rule` (the zoo's first configs), `advice.gate` and `advice.advice_budget` (the names before
    advice.query_rule and advice.advice_cap) give the same config, recorded under today's names; a record or
    checkpoint config written under the old names compares equal to today's (resume, skip, cost)."""
    from qdp.config import to_dict, upgrade
    from qdp.engine.checkpoint import config_differences
    from qdp.overrides import parse_sets

    for rule in QUERY_RULES:
        for old in ("advice.rule", "advice.gate"):
            by_alias = make_config({"method": "qdp-hrl", **parse_sets([f"{old}={rule}"])})
            assert by_alias == make_config({"method": "qdp-hrl", "advice.query_rule": rule})
            assert {"rule", "gate"}.isdisjoint(to_dict(by_alias)["advice"])
    capped = make_config({"method": "phrl", "advice.advice_budget": 40})
    assert capped.advice.advice_cap == 40 and "advice_budget" not in to_dict(capped)["advice"]
    with pytest.raises(ConfigError, match="'advice.rule' is another name for 'advice.query_rule'.*give one"):
        make_config({"advice.rule": "risk", "advice.query_rule": "novelty"})
    with pytest.raises(ConfigError, match="'advice.query_rule' must be one of"):
        make_config({"advice.gate": "noveltyy"})

    today = to_dict(capped)
    recorded = {**today, "advice": {("gate" if k == "query_rule" else "advice_budget" if k == "advice_cap" else k): v
                                    for k, v in today["advice"].items()}}
    assert "gate" in recorded["advice"] and upgrade(recorded) == today and upgrade(today) == today
    assert config_differences(recorded, today) == []
    assert config_differences(recorded, to_dict(make_config({"method": "phrl"}))) == ["advice.advice_cap"]


def test_context_switches_count_prompts_after_a_step_without_one():
    advice, critic = advice_for("novelty", seeds=1, target_rate=0.25, rule_window=4), Critic()
    for d in (1.0, 3.0, 2.0, 4.0, 5.0, 0.5):  # asks: yes (empty window), yes, no, yes, yes, no
        critic.values = torch.tensor([[d, 0.0]])
        advice.act(torch.zeros(1, 3), torch.zeros(1, 1), critic, 1)
    assert advice.counters["asked"].item() == 4 and advice.counters["switches"].item() == 2  # runs T T . T T .
    counts = advice.episode_counts()
    advice.end_episodes([0], counts, torch.zeros(1).numpy())
    assert advice.counters["switches"].item() == 0 and not advice.prompted.item()  # a new episode starts afresh


def test_a_log_recorded_before_a_column_was_added_goes_on_without_it(tmp_path):
    from qdp.engine.runlog import EPISODE_COLUMNS, CsvLog
    from qdp.study.runs import read_episodes

    old = [c for c in EPISODE_COLUMNS if c != "switches"]
    path = tmp_path / "episodes.csv"
    path.write_text(",".join(old) + "\n" + ",".join("1" for _ in old) + "\n")
    log = CsvLog(path, EPISODE_COLUMNS)  # a resumed run of before 2026-12-17
    log.write({c: 2 for c in EPISODE_COLUMNS})
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(old) and lines[2] == ",".join("2" for _ in old)  # same columns as its header
    table = read_episodes(path, "qdp-hrl", 0)
    assert table["switches"].isna().all() and len(table) == 2
    path.write_text("episode,step\n1,1\n")
    with pytest.raises(ValueError, match="not a log of this run"):
        CsvLog(path, EPISODE_COLUMNS).write({c: 3 for c in EPISODE_COLUMNS})


def test_thresholds_at_several_rates_are_each_rate_s_threshold():
    from qdp.engine.advice import gates

    window = torch.tensor([[5.0, 1.0, 3.0, float("-inf")], [2.0, 8.0, 4.0, 6.0]])
    both = gates.window_thresholds(window, (0.25, 0.75))
    assert [t.tolist() for t in both] == [gates.window_threshold(window, r).tolist() for r in (0.25, 0.75)]
    # k = round(rate x (filled + 1)): 1 and 3 of row 0's 3 filled values, 1 and 4 of row 1's 4
    assert both[0].tolist() == [5.0, 8.0] and both[1].tolist() == [1.0, 2.0]


def test_novelty_and_hysteresis_read_the_size_of_the_disagreement_not_its_sign():
    # the same scores as above with the twins swapped (Q1 - Q2 negative): |Q1 - Q2| asks alike
    advice, critic = advice_for("novelty", target_rate=0.25, rule_window=4), Critic()
    asks = [step(advice, critic, [[0.0, d], [0.0, 1.0]]) for d in (1.0, 3.0, 2.0, 4.0, 2.5)]
    assert [a[0] for a in asks] == [True, True, False, True, False]
    assert advice.rule.window[0].tolist() == [3.0, 2.0, 4.0, 2.5]
    assert torch.allclose(advice.rule.sums["disagreement"], torch.tensor([12.5, 5.0]))
    sequence = [1.0, 9.0, 6.0, 6.5, 6.0, 1.0, 1.2]
    advice, critic = advice_for("hysteresis", seeds=1, target_rate=0.2, stop_rate=0.6, rule_window=5), Critic()
    assert [step(advice, critic, [[0.0, d]])[0] for d in sequence] == [True, True, True, True, True, False, False]
    assert torch.allclose(advice.rule.sums["disagreement"], torch.tensor([sum(sequence)]))


def test_risk_logs_the_signed_disagreement_like_qdp():
    advice, critic = advice_for("risk", target_rate=0.25, rule_window=4), Critic()
    for q in (5.0, 1.0, 3.0, 0.5):
        step(advice, critic, [[q, q + 1.0], [2.0, 0.5]])
    assert torch.allclose(advice.rule.sums["disagreement"], torch.tensor([-4.0, 6.0]))  # Q1 - Q2: -1 and +1.5, 4 steps


def test_a_window_with_one_score_has_it_as_every_rates_threshold():
    # one filled slot: k = round(0.9 x 2) = 2 is capped at the one filled value (not the empty slot's -inf)
    window = torch.tensor([[INF, INF, INF, 3.0]])
    assert [t.item() for t in gates.window_thresholds(window, (0.1, 0.9))] == [3.0, 3.0]
    assert gates.window_threshold(window, 0.9).item() == 3.0


def test_who_was_prompted_last_survives_a_checkpoint():
    # a resumed run must not count a context switch for a seed that was already being prompted when it stopped
    advice = advice_for("qdp")
    advice.prompted = torch.tensor([True, False])
    again = advice_for("qdp")
    again.load_state_dict(advice.state_dict())
    assert again.prompted.tolist() == [True, False]
    old = advice.state_dict()
    del old["prompted"]  # a checkpoint from before context switches were counted: nobody was prompted
    fresh = advice_for("qdp")
    fresh.load_state_dict(old)
    assert fresh.prompted.tolist() == [False, False]


def test_an_ended_episode_forgets_only_its_seeds_prompt_and_hands_the_returns_to_the_advisor():
    class Recording(Fixed):
        def end_episodes(self, done, returns=None):
            self.got = (list(done), returns)

    advisor = Recording([[0.5]] * 2)
    config = dataclasses.replace(AdviceConfig(), query_rule="qdp", queue_len=2)
    advice = Advice(config, 0.0, 2, build_rule(config, (0, 1), 3, 1, 0.0, {}, CPU), advisor, None, CPU)
    advice.prompted = torch.tensor([True, True])
    returns = np.array([-120.0, -80.0])
    advice.end_episodes([0], advice.episode_counts(), returns)
    # seed 0's next prompt is a new switch; seed 1, still in its episode, is still being prompted
    assert advice.prompted.tolist() == [False, True]
    assert advisor.got[0] == [0] and advisor.got[1] is returns  # noise models and people see the episodes' returns
