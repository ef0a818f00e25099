# The default (laptop) study: all four tasks, four methods, 3 seeds, on the fast path, within 60 minutes from a
# fresh clone on 2 cores (issue 14; the measured time is in the README's "Measured" section).
# Budgets (envs/<task>.yaml `budgets.default`) come from the fast path's measured rates at 3 seeds per job,
# one thread, beside another job (docs/performance.md, learning checks of 2026-12-14): LunarLander TD3
# 92 env steps/s per seed, QDP-HRL 52 (the expert's action, the disagreement and the advantage loss), about
# the same on Walker2d; PHRL between. The four methods of a task cost ~0.064 s of one core per step of
# budget, so 2 cores x ~46 min of training buy ~80k steps of budget over the four tasks: Pendulum 15k
# (75 episodes: advice stops and the curves meet the expert's within them), LunarLander 25k and the two
# walkers 20k each (their early phase, where advice matters most). Paper scale: config/paper.yaml.
name: default
tasks: [pendulum, lunarlander, bipedal_hardcore, walker2d]
methods: [td3, phrl, qdp-hrl, qdp-subhrl]
seeds: [0, 1, 2]
seed_group: 3
budget: default
eval_every: 5000
eval_episodes: 10
experts_dir: experts
pretrain_steps: {pendulum: 40000, lunarlander: 600000, bipedal_hardcore: 300000, walker2d: 1500000}  # the shipped experts' budgets
smoothing_window: 10
