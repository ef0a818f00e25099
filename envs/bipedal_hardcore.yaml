# Task card (docs/method.md §2). In this project envs/ holds task cards, not conda environments.
id: bipedal_hardcore
make: BipedalWalker-v3
kwargs: {hardcore: true}
max_episode_steps: 2000
success_threshold: 300
r_max: 300                   # I_R = 150
t_h: 2
wrappers:
  # paper §V-D: the -100 fall reward is replaced by -1 for training; logs keep the raw return too
  - {name: fall_reward, fall_reward: -100, replacement: -1}
expert_target: 300           # rarely reached by TD3: the best checkpoint is kept and the record says so
subexpert_level: 0.5          # issue 4: half the expert's level above a random policy, chosen after training
budgets:
  ci: 3000
  default: 20000             # the early phase (default profile: 60 min for all four tasks)
  paper: 3000000
human_controls:              # advice.advisor=human: two sticks (left: leg 1 hip/knee, right: leg 2) or Q/A W/S O/L P/;
  - {name: hip1, minus: a, plus: q, rest: 0.0, axis: 0}
  - {name: knee1, minus: s, plus: w, rest: 0.0, axis: 1, invert: true}
  - {name: hip2, minus: l, plus: o, rest: 0.0, axis: 3}
  - {name: knee2, minus: ";", plus: p, rest: 0.0, axis: 4, invert: true}
