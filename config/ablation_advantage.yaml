# Ablation of the advantage loss (docs/method.md §4: lambda, the per-sample clamp and q1|both get their defaults
# from this study). Every variant is qdp-hrl with a few keys changed; td3 and no-loss QDP bracket them.
name: ablation_advantage
tasks: [pendulum]
methods: [td3, qdp-noadv, qdp-l0.1, qdp-l1, qdp-l1-clamp1, qdp-l1-both]
seeds: [0, 1, 2, 3, 4]
seed_group: 5
budget: default
eval_every: 5000
eval_episodes: 10
set: {td3.compile: true, td3.hidden_dtype: float32}  # as the study was run (docs/ablation_advantage.md): compiled float32, before bfloat16 became the default
variants:
  qdp-noadv: {method: qdp-hrl, set: {advice.advantage_loss: false}}
  qdp-l0.1: {method: qdp-hrl, set: {advice.advantage_weight: 0.1}}
  qdp-l1: {method: qdp-hrl, set: {advice.advantage_weight: 1.0}}
  qdp-l1-clamp1: {method: qdp-hrl, set: {advice.advantage_weight: 1.0, advice.advantage_clamp: 1.0}}
  qdp-l1-both: {method: qdp-hrl, set: {advice.advantage_weight: 1.0, advice.advantage_critics: both}}
