"""Cross-task score matrices when tasks ran different seeds."""

import numpy as np
import pandas as pd
import pytest

from qdp.study.tables import score_matrices


def test_score_matrices_keep_the_seeds_every_task_ran():
    rows = [{"task": "pendulum", "method": "td3", "seed": s, "final_score": 0.1 * s} for s in range(10)]
    rows += [{"task": "walker2d", "method": "td3", "seed": s, "final_score": 1.0 + s} for s in range(3)]
    matrix = score_matrices(pd.DataFrame(rows), ["walker2d", "pendulum"], ["td3"])["td3"]
    np.testing.assert_allclose(matrix, [[1.0, 0.0], [2.0, 0.1], [3.0, 0.2]])  # columns in the order asked


def _runs(tasks, methods, seeds, returns):
    """Episode and eval tables of tiny runs: 20 episodes of 10 steps; returns[task][method] is each seed's level."""
    episodes, evals = [], []
    for task in tasks:
        for method in methods:
            for seed in seeds:
                level = returns[task][method] + seed
                for episode in range(1, 21):
                    episodes.append({"task": task, "method": method, "seed": seed, "episode": episode,
                                     "step": 10 * episode, "length": 10, "return_raw": level, "r_episode": level,
                                     "advice": int(method != "td3" and episode < 5), "queries": 1, "abstained": 0})
                evals.append({"task": task, "method": method, "seed": seed, "step": 200, "return_raw_mean": level})
    return pd.DataFrame(episodes), pd.DataFrame(evals)


def test_a_task_whose_expert_does_not_beat_random_is_left_out_of_the_normalised_statistics(capsys):
    from qdp.study.tables import compute
    from qdp.tasks import get_card

    tasks, methods, seeds = ["pendulum", "lunarlander"], ["td3", "qdp-hrl"], [0, 1, 2]
    episodes, evals = _runs(tasks, methods, seeds, {"pendulum": {"td3": -1400.0, "qdp-hrl": -1300.0},
                                                    "lunarlander": {"td3": -100.0, "qdp-hrl": 100.0}})
    experts = {"pendulum": {"expert": {"eval_mean": -1365.0}}, "lunarlander": {"expert": {"eval_mean": 200.0}}}
    randoms = {"pendulum": {"mean": -1303.0}, "lunarlander": {"mean": -200.0}}  # Pendulum's expert is worse
    result = compute(episodes, evals, {t: get_card(t) for t in tasks}, experts, randoms, {t: 200 for t in tasks},
                     methods, [], window=3, reps=50, seed=0)
    assert "pendulum: the expert's evaluation return (-1365.0) does not beat" in capsys.readouterr().err
    per_seed = result["per_seed"].set_index(["task", "method", "seed"])
    assert per_seed.loc["pendulum", "final_score"].isna().all()
    assert per_seed.loc[("lunarlander", "qdp-hrl", 1), "final_score"] == (101.0 + 200.0) / 400.0
    aggregates = result["aggregates"].set_index(["method", "metric"])
    assert set(aggregates["tasks"]) == {"lunarlander"}
    assert aggregates.loc[("td3", "mean"), "value"] == ((-100.0 + 1.0) + 200.0) / 400.0  # over lunarlander alone
    assert set(result["improvement"]["versus"]) == {"td3"}

    experts["lunarlander"]["expert"]["eval_mean"] = -300.0  # now no task can be normalised: empty, not a crash
    result = compute(episodes, evals, {t: get_card(t) for t in tasks}, experts, randoms, {t: 200 for t in tasks},
                     methods, [], window=3, reps=50, seed=0)
    assert result["aggregates"].empty and result["improvement"].empty and result["efficiency"].empty
    assert list(result["aggregates"].columns) == ["method", "metric", "value", "ci_low", "ci_high", "tasks"]
    assert result["profile"][1] == {}


def test_sample_efficiency_reads_each_seeds_last_evaluation_up_to_each_fraction_of_the_budget():
    from qdp.study.tables import sample_efficiency

    # one task of 1000 steps, random 0 and expert 100; evaluations at 500 and 1000 steps (and one past the budget)
    rows = [{"task": "t", "method": m, "seed": s, "step": step, "return_raw_mean": value}
            for m, values in (("a", (50.0, 100.0)), ("b", (20.0, 40.0))) for s in range(4)
            for step, value in zip((500, 1000), values)]
    rows += [{"task": "other", "method": "a", "seed": 0, "step": 500, "return_raw_mean": -1e6}]  # not in totals
    table = sample_efficiency(pd.DataFrame(rows), {"t": 1000}, {"t": (0.0, 100.0), "other": (0.0, 1.0)}, ["a", "b"],
                              reps=50, seed=0, points=2)
    assert list(table.columns) == ["method", "step", "value", "ci_low", "ci_high"]
    got = {(r.method, r.step): (r.value, r.ci_low, r.ci_high) for r in table.itertuples()}
    # every seed alike: IQM and its interval are the value itself
    assert got == {("a", 0.5): (0.5, 0.5, 0.5), ("b", 0.5): (0.2, 0.2, 0.2),
                   ("a", 1.0): (1.0, 1.0, 1.0), ("b", 1.0): (0.4, 0.4, 0.4)}
    # an evaluation at exactly a fraction's step counts; at 10 points the first fraction (100 steps) has none:
    # no row there, the later fractions still come
    ten = sample_efficiency(pd.DataFrame(rows), {"t": 1000}, {"t": (0.0, 100.0)}, ["a", "b"], reps=50, seed=0)
    assert sorted(set(ten["step"].round(3))) == [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    assert ten[(ten["method"] == "b") & (ten["step"].round(3) == 0.9)]["value"].item() == 0.2
    # a method never evaluated: no fraction has both methods' scores
    only_a = pd.DataFrame([r for r in rows if r["method"] == "a"])
    assert sample_efficiency(only_a, {"t": 1000}, {"t": (0.0, 100.0)}, ["a", "b"], reps=50, seed=0).empty
    empty = sample_efficiency(pd.DataFrame(rows), {}, {}, ["a", "b"], reps=50, seed=0)
    assert empty.empty and list(empty.columns) == ["method", "step", "value", "ci_low", "ci_high"]


def test_compute_builds_every_table_from_the_same_per_seed_rows():
    import dataclasses

    from qdp.study.cost import render_fps
    from qdp.study.tables import compute
    from qdp.tasks import get_card

    tasks, methods, seeds = ["lunarlander", "pendulum"], ["td3", "phrl"], [0, 1, 2]
    episodes, evals = _runs(tasks, methods, seeds, {"pendulum": {"td3": -1000.0, "phrl": -500.0},
                                                    "lunarlander": {"td3": -100.0, "phrl": 100.0}})
    experts = {"pendulum": {"expert": {"eval_mean": -150.0}}, "lunarlander": {"expert": {"eval_mean": 200.0}}}
    randoms = {"pendulum": {"mean": -1300.0}, "lunarlander": {"mean": -200.0}}
    # the paper's length here: the runs' 200 env steps (a shorter run is an early phase, its final score not judged)
    cards = {t: dataclasses.replace(get_card(t), budgets={"paper": 200}) for t in tasks}
    claim = {"id": "c", "task": "lunarlander", "source": "", "kind": "more", "metric": "final_score",
             "method": "phrl", "versus": "td3", "text": ""}
    result = compute(episodes, evals, cards, experts, randoms, {t: 200 for t in tasks}, methods, [claim],
                     window=3, reps=50, seed=0)
    per_seed = result["per_seed"]
    assert len(per_seed) == 12 and list(per_seed.index) == list(range(12))
    # each task's own episodes, gate and threshold: lunarlander's td3 seed 2 returns -98 on every episode
    row = per_seed.set_index(["task", "method", "seed"]).loc[("lunarlander", "td3", 2)]
    assert row["final_return"] == -98.0 and row["episodes"] == 20 and row["monitoring_steps"] == 200
    assert row["final_return_train"] == -98.0  # its own task's training episodes, not the other task's
    assert set(result["aggregates"]["tasks"]) == {"lunarlander pendulum"}
    # no qdp-hrl among the methods: the first one is the target of P(improvement)
    assert set(result["improvement"]["method"]) == {"td3"} and set(result["improvement"]["versus"]) == {"phrl"}
    taus, profile = result["profile"]
    np.testing.assert_allclose(taus, np.linspace(-0.5, 1.5, 81))
    assert set(profile) == set(methods) and profile["td3"].shape == (81,)
    assert set(result["efficiency"]["method"]) == set(methods) and result["efficiency"]["step"].max() == 1.0
    cost = result["human_cost"].set_index(["task", "method"])
    fps = render_fps(cards["pendulum"])
    watched = cost.loc[("pendulum", "phrl"), "monitoring_steps"]
    assert watched > 0 and cost.loc[("pendulum", "phrl"), "watch_min_at_render_rate"] == watched / fps / 60.0
    claims = result["claims"]
    assert list(claims["id"]) == ["c"] and claims["verdict"].item() == "reproduced"  # 100 vs -100, 3 seeds each
    # the seed given reaches every bootstrap
    other = compute(episodes, evals, cards, experts, randoms, {t: 200 for t in tasks}, methods, [claim],
                    window=3, reps=50, seed=1)
    spread = episodes.assign(return_raw=episodes["return_raw"] + 30.0 * (episodes["seed"] % 2))
    a = compute(spread, evals.assign(return_raw_mean=evals["return_raw_mean"] * (1 + 0.1 * evals["seed"])), cards,
                experts, randoms, {t: 200 for t in tasks}, methods, [claim], window=3, reps=50, seed=0)
    b = compute(spread, evals.assign(return_raw_mean=evals["return_raw_mean"] * (1 + 0.1 * evals["seed"])), cards,
                experts, randoms, {t: 200 for t in tasks}, methods, [claim], window=3, reps=50, seed=1)
    assert not a["aggregates"].equals(b["aggregates"]) and not a["efficiency"].equals(b["efficiency"])
    close_episodes, close_evals = _runs(tasks, methods, seeds, {"pendulum": {"td3": -1000.0, "phrl": -999.0},
                                                                "lunarlander": {"td3": 0.0, "phrl": 1.0}})
    c, d = (compute(close_episodes, close_evals, cards, experts, randoms, {t: 200 for t in tasks}, methods, [],
                    window=3, reps=50, seed=seed)["improvement"] for seed in (0, 1))
    assert 0 < c["probability"].item() < 1 and not c.equals(d)  # seeds overlap: the interval is drawn
    assert other["per_seed"].equals(result["per_seed"])


def test_compute_is_deterministic_in_its_seed_and_judges_claims_at_each_tasks_paper_budget():
    import dataclasses

    from qdp.study.tables import compute
    from qdp.tasks import get_card

    tasks, methods, seeds = ["lunarlander", "pendulum"], ["td3", "phrl"], [0, 1, 2, 3, 4]
    episodes, evals = _runs(tasks, methods, seeds, {"pendulum": {"td3": -1000.0, "phrl": -150.0},
                                                    "lunarlander": {"td3": 0.0, "phrl": 1.0}})
    # every (3 + seed)-th episode fails: success rates differ by seed (0.7 to 0.9), so intervals are drawn
    episodes["return_raw"] += np.where(episodes["episode"] % (3 + episodes["seed"]) == 0, -400.0, 0.0)
    experts = {"pendulum": {"expert": {"eval_mean": -150.0}}, "lunarlander": {"expert": {"eval_mean": 200.0}}}
    randoms = {"pendulum": {"mean": -1300.0}, "lunarlander": {"mean": -200.0}}
    # the paper's figures span 10 episodes here: a claim still open after the runs' 20 cannot be decided by budget
    cards = {t: dataclasses.replace(get_card(t), paper_episodes=10, budgets={"paper": 200}) for t in tasks}
    claims = [{"id": "s", "task": "pendulum", "source": "", "kind": "more", "metric": "success_rate",
               "method": "phrl", "versus": "td3", "text": ""},
              {"id": "c", "task": "lunarlander", "source": "", "kind": "less", "metric": "convergence",
               "method": "phrl", "versus": "td3", "text": ""}]
    first, again = (compute(episodes, evals, cards, experts, randoms, {t: 200 for t in tasks}, methods, claims,
                            window=3, reps=60, seed=5) for _ in range(2))
    for key in ("aggregates", "improvement", "efficiency", "claims"):
        assert first[key].equals(again[key]), key
    claims_table = first["claims"].set_index("id")
    # phrl's pendulum success rates 0.7, 0.75, 0.8, 0.85, 0.9 (median 0.8) against td3's 0: the median's bootstrap ran
    assert claims_table.loc["s", "ours"] == pytest.approx(0.8) and claims_table.loc["s", "ci_low"] > 0
    assert claims_table.loc["s", "ci_low"] < claims_table.loc["s", "ci_high"]
    assert claims_table.loc["c", "decided_by"] == "undecidable at the paper's budget"  # neither ever converged


def test_sample_efficiency_joins_tasks_by_seed_and_draws_its_intervals_from_its_seed():
    from qdp.study.tables import sample_efficiency

    # task t ran seeds 0-3, task u seeds 2-5: only seeds 2 and 3 ran both, and a seed's scores pair by its number
    # (paired by position instead, the 0.9s of t's seeds 0-1 and u's seeds 4-5 would lift the IQM to 0.6)
    t_scores, u_scores = {0: 0.9, 1: 0.9, 2: 0.2, 3: 0.3}, {2: 0.2, 3: 0.3, 4: 0.9, 5: 0.9}
    rows = [{"task": "t", "method": "a", "seed": s, "step": 1000, "return_raw_mean": 100.0 * v}
            for s, v in t_scores.items()]
    rows += [{"task": "u", "method": "a", "seed": s, "step": 1000, "return_raw_mean": 1000.0 * v}
             for s, v in u_scores.items()]
    table = sample_efficiency(pd.DataFrame(rows), {"t": 1000, "u": 1000}, {"t": (0.0, 100.0), "u": (0.0, 1000.0)},
                              ["a"], reps=50, seed=0, points=1)
    # seeds 2, 3: scores (0.2, 0.2) and (0.3, 0.3); IQM of the four = 0.25
    assert table["value"].item() == pytest.approx(0.25)
    # an evaluation one step past a fraction's budget belongs to the next fraction
    late = pd.DataFrame([{"task": "t", "method": "a", "seed": s, "step": 101, "return_raw_mean": 50.0}
                         for s in range(4)])
    ten = sample_efficiency(late, {"t": 1000}, {"t": (0.0, 100.0)}, ["a"], reps=50, seed=0)
    assert ten["step"].min() == pytest.approx(0.2)
    spread = pd.DataFrame([{"task": "t", "method": "a", "seed": s, "step": 1000, "return_raw_mean": v}
                           for s, v in enumerate((10.0, 35.0, 20.0, 80.0, 55.0))])
    once, twice = (sample_efficiency(spread, {"t": 1000}, {"t": (0.0, 100.0)}, ["a"], reps=50, seed=3, points=1)
                   for _ in range(2))
    assert once.equals(twice) and once["ci_low"].item() < once["value"].item() < once["ci_high"].item()
