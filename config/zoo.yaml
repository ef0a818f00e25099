# The query-rule zoo (issue 30, docs/zoo.md): when to ask, compared at equal advice on one TD3 engine. Every advised
# method here trains like QDP-HRL (B_h and the advantage loss, the return gate I_R, the expert advisor); only the
# query rule (advice.query_rule) and its budget differ, so differences in score come from *when* advice is asked.
#   qdp-hrl, qdp-cap-low, qdp-cap-high   the paper's rule, uncapped and capped at ~1/3 and ~2/3 of what it spends
#                                        uncapped, per task (a variant's task_set): Pendulum 200 and 400 of ~650 advised
#                                        steps per seed (zoo qdp-hrl); LunarLander at 100k 2400 and 4800 of ~7200
#                                        (the replication's QDP-HRL by 100k steps, 7055-7379)
#   random-p02, random-p07, random-p20   random asking (PHRL's rule with the advantage loss) at three probabilities
#   novelty, risk, hysteresis            ThriftyDAgger / LazyDAgger-style rules at a 7% target ask rate
#   always                               every gate-open step: the upper bound of advice
#   random@<rule>                        random asking matched to <rule>'s advice (rule match_advice): the comparison
#                                        "rule beats random at equal advice" (analysis/reference/zoo_claims.yaml); not
#                                        for `always`, whose match would ask on every gate-open step too (p = 1): it
#                                        was dropped on 2026-12-22 before either had run (docs/zoo.md)
# Pendulum first (10 seeds, the paper's 200 episodes; its cells trained at fa0bf4d and 239e670, before lunarlander
# was added here, and the rest from c3b8375), then LunarLander at the shipped 100k steps and 5 seeds (docs/zoo.md says
# why not phase two's 300k), from c3b8375; these commits differ in config only (the same qdp/engine).
# Measured (docs/zoo.md, status): a 5-seed Pendulum job trains 41.5 min beside another (~160 seed-steps/s for the
# machine), so Pendulum's 32 jobs are ~11 h here and LunarLander's 16 methods x 5 seeds x 100k ~14 h (30 and 15
# since random@always left; on 2026-12-22's host an advised 5-seed Pendulum job ran at 6-8 env steps/s beside
# another, about half the earlier sessions' rate: docs/zoo.md).
name: zoo
tasks: [pendulum, lunarlander]
methods: [td3, qdp-hrl, qdp-cap-low, qdp-cap-high, random-p02, random-p07, random-p20, novelty, risk, hysteresis, always,
          random@qdp-hrl, random@novelty, random@risk, random@hysteresis]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
task_seeds: {lunarlander: [0, 1, 2, 3, 4]}
seed_group: 5
# LunarLander: one seed per job (2026-12-22, before any LunarLander cell ran), as the replication's phase two: two
# such jobs side by side gave 163 seed-steps/s on this CPU, and one 5-seed job alone 88.5 (docs/performance.md,
# "Phase two's job shape": two at most ~177), and a job is ~20-40 min instead of ~1.5-3 h, so one always fits a 3-hour session (a
# cut job restarts from zero on a fresh machine). Every LunarLander cell has this shape; Pendulum's stay 5-seed.
task_seed_group: {lunarlander: 1}
steps: {pendulum: 40000, lunarlander: 100000}
eval_every: 10000
eval_episodes: 10
checkpoint_every: 25000
experts_dir: experts
smoothing_window: 10
claims: analysis/reference/zoo_claims.yaml
title: "Which rule for when to ask buys the most learning per piece of advice?"
extensions: "each query rule against random asking that spends its advice"
set: {td3.hidden_dtype: float32}           # compiled float32 (the default's fallback on a CPU without bf16, said once)
variants:
  qdp-cap-low: {method: qdp-hrl, task_set: {pendulum: {advice.advice_cap: 200}, lunarlander: {advice.advice_cap: 2400}}}
  qdp-cap-high: {method: qdp-hrl, task_set: {pendulum: {advice.advice_cap: 400}, lunarlander: {advice.advice_cap: 4800}}}
  random-p02: {method: qdp-hrl, set: {advice.query_rule: bernoulli, advice.bernoulli_p: 0.02}}
  random-p07: {method: qdp-hrl, set: {advice.query_rule: bernoulli, advice.bernoulli_p: 0.07}}
  random-p20: {method: qdp-hrl, set: {advice.query_rule: bernoulli, advice.bernoulli_p: 0.2}}
  novelty: {method: qdp-hrl, set: {advice.query_rule: novelty}}
  risk: {method: qdp-hrl, set: {advice.query_rule: risk}}
  hysteresis: {method: qdp-hrl, set: {advice.query_rule: hysteresis}}
  always: {method: qdp-hrl, set: {advice.query_rule: always}}
  random@qdp-hrl: {method: qdp-hrl, set: {advice.query_rule: bernoulli}, match_advice: qdp-hrl}
  random@novelty: {method: qdp-hrl, set: {advice.query_rule: bernoulli}, match_advice: novelty}
  random@risk: {method: qdp-hrl, set: {advice.query_rule: bernoulli}, match_advice: risk}
  random@hysteresis: {method: qdp-hrl, set: {advice.query_rule: bernoulli}, match_advice: hysteresis}
