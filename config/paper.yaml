# The paper's scale: 10 seeds; Pendulum 200, LunarLander ~800, Walker2d 3500 episodes.
name: paper
tasks: [pendulum, lunarlander, bipedal_hardcore, walker2d]
methods: [td3, phrl, qdp-hrl, qdp-subhrl]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
seed_group: 5
budget: paper
eval_every: 10000
eval_episodes: 10
experts_dir: experts
smoothing_window: 10
