# CI mini-replication: every method on every task, 2 seeds, tiny networks and budgets, own tiny experts.
name: ci
tasks: [pendulum, lunarlander, bipedal_hardcore, walker2d]
methods: [td3, phrl, qdp-hrl, qdp-subhrl, novelty]   # novelty: one cell of the query-rule zoo (config/zoo.yaml)
seeds: [0, 1]
seed_group: 2
budget: ci
eval_every: 0
eval_episodes: 2
checkpoint_every: 500
experts_dir: results/ci/experts
pretrain_steps: {pendulum: 1000, lunarlander: 1000, bipedal_hardcore: 1000, walker2d: 1000}
pretrain_seeds: [0]
set: {td3.hidden: 64, td3.batch_size: 64, td3.learning_starts_episodes: 0.25,
      advice.expert_check: false}   # CI's 1000-step experts are near-random by design: advise with them anyway
smoothing_window: 3
variants:
  novelty: {method: qdp-hrl, set: {advice.query_rule: novelty}}
