# The paper's claims, each with its source figure and the computed quantity it is checked against.
# Metrics (per seed, from episodes.csv):
#   convergence   first episode after which the moving-average raw return (smoothing_window episodes)
#                 stays above the task's success threshold; none if it never settles there
#   last_advice   last training episode in which any advice was given (0 if none; none if the run still
#                 gave advice in its last 10% of episodes: it had not stopped)
#   advice_total  advice given over the whole run
#   success_rate  fraction of training episodes whose raw return exceeds the success threshold (Fig. 5...)
#   final_score   expert-normalised final deterministic evaluation return
# Right-censoring: a seed with no convergence or last_advice value ran out of budget first, so its value
# lies beyond its number of episodes; it enters the statistics at that bound, where this is conservative.
# Kinds and verdicts (95% bootstrap intervals over seeds; fewer than 3 seeds: not enough to say):
#   value:  reproduced if the paper's value lies in our interval widened by `tolerance` x paper value,
#           not reproduced if it lies outside. With censored seeds the interval (of the bounds) is a lower
#           bound: not reproduced if even it lies above the paper's value + tolerance, else not enough
#   less:   metric(method) < factor x metric(versus) (factor 1 unless given): reproduced if the interval
#           of factor x versus - method is above 0, not reproduced if below 0, otherwise not enough to say.
#           Censored seeds of `versus` enter at their bound (a lower bound of the difference: they can
#           only show "reproduced"); censored seeds of `method` likewise can only show "not reproduced";
#           censored seeds on both sides decide nothing
#   more:   metric(method) > metric(versus): reproduced if the interval of method - versus is above 0,
#           not reproduced if below 0, otherwise not enough to say (no censored metric: a bound cannot
#           show "more"; write it as `less` with the methods swapped)
#   close:  |metric(method) - metric(versus)| <= tolerance (x versus's mean with `relative: true`):
#           reproduced if the interval of the difference lies inside +-tolerance, not reproduced if it
#           lies outside, otherwise not enough to say (no censored metric: a bound cannot show "close")
# Floor: a success_rate comparison in which every seed of both methods has rate 0 (no training episode passed
#   the threshold) gets no verdict: the budget ended before the metric could tell them apart.
# What would decide an undecided claim (claims.csv `seeds_to_decide`, the report's last column): for `less`,
#   `more` and `close` without censored seeds, the seeds per method at which the 95% interval would clear the
#   deciding bound (0, or the tolerance) with 80% power if the measured difference and spread held (the
#   half-width shrinks as 1/sqrt(seeds)): seeds x ((1.96 + 0.84) / 1.96 x half-width / distance)^2. With
#   censored seeds, and for `value` claims, a longer budget decides instead.
# Rows with source "extension" are not the paper's: phrl-matched is PHRL spending QDP-HRL's advice
# (docs/deviations.md 19), first checked to spend the same (within 10%), then compared at equal advice.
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
- {id: fewer_lunar, task: lunarlander, source: "Fig. 10", kind: less, metric: advice_total, method: qdp-hrl, versus: phrl,
   text: "QDP-HRL needs fewer suggestions than PHRL (LunarLander)"}
- {id: lunar_advice_qdp, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: qdp-hrl, paper_value: 50, tolerance: 0.25,
   text: "QDP-HRL's advice stops after about 50 episodes"}
- {id: lunar_advice_phrl, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: phrl, paper_value: 200, tolerance: 0.25,
   text: "PHRL's advice stops after about 200 episodes"}
- {id: lunar_advice_sub, task: lunarlander, source: "Fig. 10", kind: value, metric: last_advice, method: qdp-subhrl, paper_value: 50, tolerance: 0.25,
   text: "QDP-subHRL's advice stops after about 50 episodes"}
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
- {id: pendulum_matched_advice, task: pendulum, source: extension, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (Pendulum)"}
- {id: pendulum_matched_score, task: pendulum, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (Pendulum)"}
- {id: pendulum_matched_faster, task: pendulum, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (Pendulum)"}
- {id: lunar_matched_advice, task: lunarlander, source: extension, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (LunarLander)"}
- {id: lunar_matched_score, task: lunarlander, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (LunarLander)"}
- {id: lunar_matched_faster, task: lunarlander, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (LunarLander)"}
- {id: hardcore_matched_advice, task: bipedal_hardcore, source: extension, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (BipedalWalker hardcore)"}
- {id: hardcore_matched_score, task: bipedal_hardcore, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (BipedalWalker hardcore)"}
- {id: walker_matched_advice, task: walker2d, source: extension, kind: close, metric: advice_total, method: phrl-matched, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "phrl-matched spends QDP-HRL's advice, within 10% (Walker2d)"}
- {id: walker_matched_score, task: walker2d, source: extension, kind: more, metric: final_score, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL ends with a higher score than random asking (Walker2d)"}
- {id: walker_matched_faster, task: walker2d, source: extension, kind: less, metric: convergence, method: qdp-hrl, versus: phrl-matched,
   text: "At equal advice, QDP-HRL converges faster than random asking (Walker2d)"}
