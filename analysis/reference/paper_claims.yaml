# The paper's claims, each with its source figure and the computed quantity it is checked against.
# Metrics (per seed, from episodes.csv and evals.csv), each read every reasonable way (qdp/study/claims.py READINGS;
# the first reading is the primary one, the verdict; the others' verdicts are listed beside it, and a verdict is
# *robust* only where every reading gives the same one):
#   convergence   the episode at which the moving-average raw return (smoothing_window episodes, full windows
#                 only: episode smoothing_window at the earliest) first exceeds the task's success threshold (primary: where a reader of the reward figure sees the curve
#                 reach the level), or the first episode after which it stays above it to the end, or the first
#                 crossing counted in env steps (is "faster" also true per sample?; not for `value` claims, whose
#                 paper value is in episodes), or the episodes trained when the first periodic evaluation (the
#                 agent alone: no advice, no noise) passed it (an advised method's training returns include the
#                 steps its expert flew); none if never
#   last_advice   last training episode in which any advice was given (0 if none; none if the run still
#                 gave advice in its last 10% of episodes: it had not stopped)
#   advice_total  advice given over the whole run
#   success_rate  fraction of training episodes whose raw return exceeds the success threshold, compared by the
#                 median over seeds (primary: the paper's success figures are box plots) and by the mean
#   final_score   expert-normalised final return: the mean raw return of the last 10% of training episodes
#                 (primary: the paper's reward figures plot the training return), the last deterministic
#                 evaluation, or the mean of the last 3 evaluations
# Right-censoring: a seed with no convergence or last_advice value ran out of budget first, so its value lies
# beyond its number of episodes (its bound). A comparison of two methods on such a metric is made over their common
# horizon: every seed of both is censored at the shortest budget of any seed of either (in episodes, or env steps
# for the env-steps reading; `factor` scales versus's budget as it scales its values), so both were watched as long
# (Gehan's test is exact only under equal censoring; tests/test_verdicts.py measures it with unequal budgets).
# Verdicts (qdp/study/verdicts.py; each one-sided test at the 5% level, so a verdict is wrong in its direction at
# most 5% of the time whatever the seeds' distribution; tests/test_verdicts.py measures it on simulated null data):
#   less / more   an exact permutation test over seeds (every relabelling of the pooled seeds, 10 against 10
#           included; Monte Carlo with 20000 when there are more than 200000) of the difference in the reading's statistic (mean or
#           median): reproduced if p <= 0.05 in the claimed direction and the 95% interval shown (below) excludes
#           0 on that side, not reproduced if both say the other direction, otherwise not enough to say (the
#           interval only makes the test stricter: a rejection of the exact test alone is at most 5% likely
#           under the null, and a verdict never contradicts the interval next to it). On a censored metric, Gehan's test: the same permutation of a
#           score that counts, for each pair of seeds, only an order that is certain (a censored seed is later
#           than an observed one below its bound). `factor` (fewer than half: 0.5) scales `versus`'s values.
#           The 95% interval: Welch-t of the difference of means; a percentile bootstrap for medians.
#           `paired: true` (the zoo's "beats random" claims, the confirmation study's): the same rule on the seeds
#           both methods have, seed by seed: an exact sign-flip test of the mean per-seed difference (every one of
#           the 2^n sign patterns; Monte Carlo beyond 200000) and the 95% Student-t interval of the differences;
#           means only, 5 seeds in common at least (1/2^5 = 0.031; 4 cannot reach 0.05), and no verdict from a
#           reading on which a seed was censored (no bound stands in for a paired value).
#   value   an equivalence test: the 90% Student-t interval of the mean (two one-sided 5% tests) inside the
#           paper's value +- tolerance x value is reproduced, wholly outside it not reproduced, otherwise not
#           enough to say. With censored seeds the interval (of the bounds) is a lower bound: only "not
#           reproduced" (even the lower bound is later than the paper's value + tolerance) can be shown
#   close   |metric(method) - metric(versus)| <= tolerance (x versus's mean with `relative: true`): the same
#           equivalence test on the 90% Welch-t interval of the difference (means only: a close claim has no
#           median reading). No censored metric: a bound cannot show "close"; `more` likewise takes none
#           (write it as `less` with the methods swapped). Both equivalence tests give their answers as
#           p-values too (TOST's for "inside", the one-sided test beyond the nearer end for "outside"), which
#           join the study's family below.
# The headline (claims.csv `headline`; the report's counts and summary): the claims a study judges are one family.
#   A verdict counts only where its Benjamini-Hochberg q over the family is at most 0.05 (`q_value`, of the p for
#   "reproduced"; `q_against`, of the p for "not reproduced"); a verdict its own 5% test gives that does not
#   survive reads "nominal only" (`verdict` keeps the per-test one, shown beside it as nominal).
# Early phase: a claim about the end of training (metric final_score or convergence, `close` claims on them too)
#   whose seeds ran at most 25% of the paper's length (the task card's budgets.paper, env steps) reads "early phase"
#   under every reading: its numbers are measured and shown, never judged, and it is outside the family;
#   `decided_by` names the length that would judge it. A study all of whose claims run are its own (source
#   "extension": the query-rule zoo) asks them at its own budget, so has no early phase.
# Smallest seed count at which a verdict is possible at all: 3 seeds per method (3 against 3 has 20
#   relabellings: the most extreme one has p = 1/20 = 0.05; 2 against 2 cannot go below 1/6), and 4 for a
#   median reading (at 3 the swap of a's lowest seed with b's highest keeps both medians: p >= 2/20). Fewer: no
#   verdict. With 3 seeds "reproduced" needs every seed of one method beyond every seed of the other.
# Floor: a success_rate comparison in which every seed of both methods has rate 0 (no training episode passed
#   the threshold) gets no verdict: the budget ended before the metric could tell them apart; where fewer than 3
#   seeds of the two are off the floor, it is the budget, not the seeds, that would decide it.
# What would decide an undecided claim (claims.csv `decided_by`): "a longer budget" where a seed was censored (or
#   at the floor) before the paper's own number of episodes (task cards' paper_episodes; unknown: assumed longer),
#   "undecidable at the paper's budget" where the runs were already that long; otherwise the seeds per method at
#   which the interval would clear the deciding bound with 80% power if the measured difference and spread held
#   (seeds x (2.8 / 1.96 x half-width / distance)^2), "> 1000 seeds: no difference to find" beyond 1000. `leans`
#   says which side of the claim the measured value falls on. Suggestion-count claims against PHRL carry
#   `break_even_p`: PHRL's probability at which it would spend what the method spent, from PHRL's logged gate-open
#   steps (the paper does not give PHRL's p; we run 0.2, docs/deviations.md): the claim holds for any p above it.
# One seed out (claims.csv `one_seed_out`), a referee's check of every decided verdict: the primary reading judged
#   again with each seed of either method left out. "holds" where every such verdict is the same; "falls without
#   <method> seed <s>" names the seeds that carry it; "untestable at 3 seeds" where leaving one out leaves 2 (no
#   verdict is possible there: a 3-seed verdict rests on every seed). The summary counts verdicts that hold.
# Many claims (claims.csv `q_value`): the Benjamini-Hochberg q of each comparison's p over every comparison in the
#   table; a "reproduced" with q > 0.05 would not survive a 5% false-discovery-rate control (the caveats count them).
# Rows with source "extension" are not the paper's: phrl-matched is PHRL spending QDP-HRL's advice
# (docs/deviations.md 19), first checked to spend the same (within 10%), then compared at equal advice.
# `check: true` marks a design check (what a comparison rests on, such as that spend check), not a finding: the
#   report says the checks apart from the counts (each at its own 5% test); they stay in the false-discovery family
#   (a larger family is the more cautious one).
- {id: pendulum_faster, task: pendulum, source: "Fig. 4", kind: less, metric: convergence, method: qdp-hrl, versus: td3,
   text: "QDP-HRL converges faster than TD3 (Pendulum)"}
- {id: pendulum_faster_phrl, task: pendulum, source: "Fig. 4", kind: less, metric: convergence, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL converges faster than PHRL (Pendulum)"}
- {id: pendulum_success_td3, task: pendulum, source: "Fig. 5", kind: more, metric: success_rate, method: qdp-hrl, versus: td3,
   text: "QDP-HRL has a higher success rate than TD3 (Pendulum)"}
- {id: pendulum_success_phrl, task: pendulum, source: "Fig. 5", kind: more, metric: success_rate, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL has a higher success rate than PHRL (Pendulum)"}
- {id: fewer_pendulum, task: pendulum, source: "Fig. 6", kind: less, metric: advice_total, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL needs fewer suggestions than PHRL (Pendulum)"}
- {id: lunar_faster_td3, task: lunarlander, source: "Fig. 8", kind: less, metric: convergence, method: qdp-hrl, versus: td3,
   text: "QDP-HRL converges faster than TD3 (LunarLander)"}
- {id: lunar_faster_phrl, task: lunarlander, source: "Fig. 8", kind: less, metric: convergence, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL converges faster than PHRL (LunarLander)"}
- {id: lunar_conv_qdp, task: lunarlander, source: "Fig. 8", kind: value, metric: convergence, method: qdp-hrl, paper_value: 120, tolerance: 0.25,
   text: "QDP-HRL converges in about 120 episodes"}
- {id: lunar_conv_phrl, task: lunarlander, source: "Fig. 8", kind: value, metric: convergence, method: phrl, paper_value: 250, tolerance: 0.25,
   text: "PHRL converges in about 250 episodes"}
- {id: lunar_conv_td3, task: lunarlander, source: "Fig. 8", kind: value, metric: convergence, method: td3, paper_value: 250, tolerance: 0.25,
   text: "TD3 converges in about 250 episodes"}
- {id: lunar_sub_close, task: lunarlander, source: "Fig. 8", kind: close, metric: final_score, method: qdp-subhrl, versus: qdp-hrl, tolerance: 0.1,
   text: "QDP-subHRL performs close to QDP-HRL (final score within 0.1 of the expert's)"}
- {id: lunar_success_td3, task: lunarlander, source: "Fig. 9", kind: more, metric: success_rate, method: qdp-hrl, versus: td3,
   text: "QDP-HRL has a higher success rate than TD3 (LunarLander)"}
- {id: lunar_success_phrl, task: lunarlander, source: "Fig. 9", kind: more, metric: success_rate, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL has a higher success rate than PHRL (LunarLander)"}
- {id: lunar_sub_success, task: lunarlander, source: "Fig. 9", kind: more, metric: success_rate, method: qdp-subhrl, versus: td3,
   text: "Under the sub-optimal expert, QDP-subHRL also reaches a high success rate: above TD3's (LunarLander)"}
- {id: fewer_lunar, task: lunarlander, source: "Fig. 10", kind: less, metric: advice_total, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL needs fewer suggestions than PHRL (LunarLander)"}
- {id: lunar_advice_qdp, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: qdp-hrl, paper_value: 50, tolerance: 0.25,
   text: "QDP-HRL's advice stops after about 50 episodes"}
- {id: lunar_advice_phrl, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: phrl, paper_value: 200, tolerance: 0.25,
   text: "PHRL's advice stops after about 200 episodes"}
- {id: lunar_advice_sub, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: qdp-subhrl, paper_value: 50, tolerance: 0.25,
   text: "QDP-subHRL's advice stops after about 50 episodes"}
- {id: lunar_advice_earlier, task: lunarlander, source: "Fig. 10", kind: less, metric: last_advice, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL's advice stops earlier than PHRL's: less monitoring (LunarLander)"}
- {id: hardcore_faster_td3, task: bipedal_hardcore, source: "Fig. 12", kind: less, metric: convergence, method: qdp-hrl, versus: td3,
   text: "QDP-HRL converges faster than TD3 (BipedalWalker hardcore)"}
- {id: hardcore_faster_phrl, task: bipedal_hardcore, source: "Fig. 12", kind: less, metric: convergence, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL converges faster than PHRL (BipedalWalker hardcore)"}
# Fig. 12's "convergence is better" is also read as the curve's height at the end of the budget (the final
# score): where no method reaches the success threshold within the budget, that is what the curve shows.
- {id: hardcore_score_td3, task: bipedal_hardcore, source: "Fig. 12", kind: more, metric: final_score, method: qdp-hrl, versus: td3,
   text: "QDP-HRL ends with a higher score than TD3 (Fig. 12's curve above TD3's; BipedalWalker hardcore)"}
- {id: hardcore_score_phrl, task: bipedal_hardcore, source: "Fig. 12", kind: more, metric: final_score, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL ends with a higher score than PHRL (Fig. 12's curve above PHRL's; BipedalWalker hardcore)"}
- {id: hardcore_sub_close, task: bipedal_hardcore, source: "Fig. 12", kind: close, metric: final_score, method: qdp-subhrl, versus: qdp-hrl, tolerance: 0.1,
   text: "QDP-subHRL performs close to QDP-HRL (final score within 0.1 of the expert's; BipedalWalker hardcore)"}
- {id: hardcore_success_td3, task: bipedal_hardcore, source: "Fig. 13", kind: more, metric: success_rate, method: qdp-hrl, versus: td3,
   text: "QDP-HRL has a higher success rate than TD3 (BipedalWalker hardcore)"}
- {id: hardcore_success_phrl, task: bipedal_hardcore, source: "Fig. 13", kind: more, metric: success_rate, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL has a higher success rate than PHRL (BipedalWalker hardcore)"}
- {id: fewer_hardcore, task: bipedal_hardcore, source: "Fig. 14", kind: less, metric: advice_total, method: qdp-hrl, versus: phrl, factor: 0.5,
   text: "QDP-HRL needs fewer than half of PHRL's suggestions (BipedalWalker hardcore)"}
- {id: walker_faster_td3, task: walker2d, source: "Fig. 16", kind: less, metric: convergence, method: qdp-hrl, versus: td3,
   text: "QDP-HRL converges faster than TD3 (Walker2d)"}
- {id: walker_faster_phrl, task: walker2d, source: "Fig. 16", kind: less, metric: convergence, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL converges faster than PHRL (Walker2d)"}
# "outperforms TD3 and PHRL in performance" (Section V-E, Fig. 16): the final score
- {id: walker_score_td3, task: walker2d, source: "Fig. 16", kind: more, metric: final_score, method: qdp-hrl, versus: td3,
   text: "QDP-HRL outperforms TD3 (final score; Walker2d)"}
- {id: walker_score_phrl, task: walker2d, source: "Fig. 16", kind: more, metric: final_score, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL outperforms PHRL (final score; Walker2d)"}
- {id: walker_conv_qdp, task: walker2d, source: "Fig. 16", kind: value, metric: convergence, method: qdp-hrl, paper_value: 1000, tolerance: 0.25,
   text: "QDP-HRL converges in about 1000 episodes"}
- {id: walker_conv_phrl, task: walker2d, source: "Fig. 16", kind: value, metric: convergence, method: phrl, paper_value: 2000, tolerance: 0.25,
   text: "PHRL needs about 2000 episodes"}
- {id: walker_conv_td3, task: walker2d, source: "Fig. 16", kind: value, metric: convergence, method: td3, paper_value: 2800, tolerance: 0.25,
   text: "TD3 needs about 2800 episodes"}
- {id: walker_conv_sub, task: walker2d, source: "Fig. 16", kind: value, metric: convergence, method: qdp-subhrl, paper_value: 1000, tolerance: 0.25,
   text: "QDP-subHRL converges in about 1000 episodes"}
- {id: walker_sub_score, task: walker2d, source: "Fig. 16", kind: more, metric: final_score, method: qdp-subhrl, versus: td3,
   text: "The sub-optimal expert helps reach good performance: QDP-subHRL ends above TD3 (Walker2d)"}
- {id: walker_success_td3, task: walker2d, source: "Fig. 17", kind: more, metric: success_rate, method: qdp-hrl, versus: td3,
   text: "QDP-HRL has a higher success rate than TD3 (Walker2d)"}
- {id: walker_success_phrl, task: walker2d, source: "Fig. 17", kind: more, metric: success_rate, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL has a higher success rate than PHRL (Walker2d)"}
- {id: walker_sub_close, task: walker2d, source: "Fig. 17", kind: close, metric: success_rate, method: qdp-subhrl, versus: qdp-hrl, tolerance: 0.1,
   text: "QDP-subHRL's success rate is similar to QDP-HRL's (within 0.1)"}
- {id: fewer_walker, task: walker2d, source: "Fig. 18", kind: less, metric: advice_total, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL needs fewer suggestions than PHRL (Walker2d)"}
- {id: walker_advice_qdp, task: walker2d, source: "Fig. 18", kind: value, metric: last_advice, method: qdp-hrl, paper_value: 700, tolerance: 0.25,
   text: "QDP-HRL's advice stops after about 700 episodes"}
- {id: walker_advice_phrl, task: walker2d, source: "Fig. 18", kind: value, metric: last_advice, method: phrl, paper_value: 1500, tolerance: 0.25,
   text: "PHRL's advice stops after about 1500 episodes"}
- {id: walker_advice_sub, task: walker2d, source: "Fig. 18", kind: value, metric: last_advice, method: qdp-subhrl, paper_value: 800, tolerance: 0.25,
   text: "QDP-subHRL's advice stops after about 800 episodes"}
- {id: walker_advice_earlier, task: walker2d, source: "Fig. 18", kind: less, metric: last_advice, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL's advice stops earlier than PHRL's: less monitoring (Walker2d)"}
- {id: pendulum_matched_advice, task: pendulum, source: extension, check: true, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (Pendulum)"}
- {id: pendulum_matched_score, task: pendulum, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (Pendulum)"}
- {id: pendulum_matched_faster, task: pendulum, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (Pendulum)"}
- {id: lunar_matched_advice, task: lunarlander, source: extension, check: true, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (LunarLander)"}
- {id: lunar_matched_score, task: lunarlander, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (LunarLander)"}
- {id: lunar_matched_faster, task: lunarlander, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (LunarLander)"}
- {id: hardcore_matched_advice, task: bipedal_hardcore, source: extension, check: true, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (BipedalWalker hardcore)"}
- {id: hardcore_matched_score, task: bipedal_hardcore, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (BipedalWalker hardcore)"}
- {id: walker_matched_advice, task: walker2d, source: extension, check: true, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (Walker2d)"}
- {id: walker_matched_score, task: walker2d, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (Walker2d)"}
- {id: walker_matched_faster, task: walker2d, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (Walker2d)"}
