# Default (laptop) profile: 2 cores, about an hour once the experts are shipped (see README).
profile: default
tasks: [pendulum, lunarlander]  # the tasks whose experts are shipped; the others join as their experts land
methods: [td3, phrl, qdp-hrl, qdp-subhrl]
seeds: [0, 1, 2]
seed_group: 3
budget: default
eval_every: 5000
eval_episodes: 10
experts_dir: experts
pretrain_steps: {pendulum: 40000, lunarlander: 600000, bipedal_hardcore: 300000, walker2d: 1500000}  # the shipped experts' budgets
smoothing_window: 10
