# Default (laptop) profile: 2 cores, 63 min measured end to end with the shipped experts (see README).
profile: default
tasks: [pendulum, lunarlander]  # issue 5: within 75 min on 2 cores; the walkers run in the ci and paper profiles
methods: [td3, phrl, qdp-hrl, qdp-subhrl]
seeds: [0, 1, 2]
seed_group: 3
budget: default
eval_every: 5000
eval_episodes: 10
experts_dir: experts
pretrain_steps: {pendulum: 40000, lunarlander: 600000, bipedal_hardcore: 300000, walker2d: 1500000}  # the shipped experts' budgets
smoothing_window: 10
