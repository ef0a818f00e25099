# Task card (docs/method.md §2). In this project envs/ holds task cards, not conda environments.
id: lunarlander
make: LunarLander-v3
kwargs: {continuous: true}
max_episode_steps: 1000
success_threshold: 200
r_max: 300                   # I_R = r_max / t_h = 150
t_h: 2
wrappers: []
expert_target: 200
subexpert_target: 150
budgets:
  ci: 3000
  default: 25000             # the early phase where advice matters (default profile: 60 min for all four tasks)
  paper: 400000              # about 800 episodes
human_controls:              # advice.advisor=human: main engine on the up arrow (off at rest), sides on left/right
  - {name: main, plus: up, rest: -1.0, axis: 1, invert: true, idle: [-1.0, 0.0], plus_label: fire}
  - {name: side, minus: left, plus: right, rest: 0.0, axis: 0, idle: [-0.5, 0.5], minus_label: left engine,
     plus_label: right engine}
human_quiet: [6, 7]          # no prompt to a person while a leg touches the ground (landing, landed or crashed)
