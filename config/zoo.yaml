# The query-rule zoo (issue 30, docs/zoo.md): when to ask, compared at equal advice on one TD3 engine. Every advised
# method here trains like QDP-HRL (B_h and the advantage loss, the return gate I_R, the expert advisor); only the
# query rule (advice.gate) and its budget differ, so differences in score come from *when* advice is asked.
#   qdp-hrl, qdp-cap200, qdp-cap400       the paper's rule, uncapped (~650 advised steps per seed on Pendulum) and capped
#   random-p02, random-p07, random-p20   random asking (PHRL's rule with the advantage loss) at three probabilities
#   novelty, risk, hysteresis            ThriftyDAgger / LazyDAgger-style rules at a 7% target ask rate
#   always                               every gate-open step: the upper bound of advice
#   random@<rule>                        random asking matched to <rule>'s advice (rule match_advice): the comparison
#                                        "rule beats random at equal advice" (analysis/reference/zoo_claims.yaml)
# Pendulum first (10 seeds, the paper's 200 episodes); LunarLander is added when the replication's phase two is done
# (one heavy job stream at a time), at the shipped 100k steps (docs/zoo.md says why not phase two's 300k).
# Planned (docs/zoo.md, "Plan"): 16 Pendulum methods x 2 jobs of 5 seeds x 40k steps = 6.4 M seed-steps; at ~170
# seed-steps/s (two 5-seed compiled float32 jobs side by side on this AMD EPYC machine: docs/performance.md, phase
# two's job shape, LunarLander's rate, a floor for Pendulum's) ~10.5 h; the first job's rate (`qdp status
# config/zoo.yaml`) confirms it. LunarLander then at the shipped 100k steps (16 x 5 seeds, ~13 h; 300k would be ~39 h).
# Not run yet (2026-12-17): the study's LunarLander runs hold the machine.
name: zoo
tasks: [pendulum]
methods: [td3, qdp-hrl, qdp-cap200, qdp-cap400, random-p02, random-p07, random-p20, novelty, risk, hysteresis, always,
          random@qdp-hrl, random@novelty, random@risk, random@hysteresis, random@always]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
seed_group: 5
steps: {pendulum: 40000}
eval_every: 10000
eval_episodes: 10
checkpoint_every: 25000
experts_dir: experts
smoothing_window: 10
claims: analysis/reference/zoo_claims.yaml
set: {td3.hidden_dtype: float32}           # compiled float32 (the default's fallback on a CPU without bf16, said once)
variants:
  qdp-cap200: {method: qdp-hrl, set: {advice.advice_budget: 200}}
  qdp-cap400: {method: qdp-hrl, set: {advice.advice_budget: 400}}
  random-p02: {method: qdp-hrl, set: {advice.gate: bernoulli, advice.bernoulli_p: 0.02}}
  random-p07: {method: qdp-hrl, set: {advice.gate: bernoulli, advice.bernoulli_p: 0.07}}
  random-p20: {method: qdp-hrl, set: {advice.gate: bernoulli, advice.bernoulli_p: 0.2}}
  novelty: {method: qdp-hrl, set: {advice.gate: novelty}}
  risk: {method: qdp-hrl, set: {advice.gate: risk}}
  hysteresis: {method: qdp-hrl, set: {advice.gate: hysteresis}}
  always: {method: qdp-hrl, set: {advice.gate: always}}
  random@qdp-hrl: {method: qdp-hrl, set: {advice.gate: bernoulli}, match_advice: qdp-hrl}
  random@novelty: {method: qdp-hrl, set: {advice.gate: bernoulli}, match_advice: novelty}
  random@risk: {method: qdp-hrl, set: {advice.gate: bernoulli}, match_advice: risk}
  random@hysteresis: {method: qdp-hrl, set: {advice.gate: bernoulli}, match_advice: hysteresis}
  random@always: {method: qdp-hrl, set: {advice.gate: bernoulli}, match_advice: always}
