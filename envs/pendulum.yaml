# Task card (docs/method.md §2). In this project envs/ holds task cards, not conda environments.
id: pendulum
make: Pendulum-v1
kwargs: {}
max_episode_steps: 200
success_threshold: -200      # an episode succeeds when its raw return exceeds this
return_gate: -800            # I_R, given directly by the paper (§V-B)
wrappers: []
expert_target: -200          # moving-average training return at which expert.pt is taken
subexpert_target: -1000      # ... and subexpert.pt (the issue says -400; docs/deviations.md 13d)
paper_episodes: 200          # the paper's Fig. 4-6 span 200 episodes; claims undecided at this length are undecidable at the paper's budget
budgets:                     # env steps per seed for each profile
  ci: 1500
  default: 15000             # 75 episodes of 200 steps (default profile: 60 min for all four tasks)
  paper: 40000               # 200 episodes x 200 steps
human_controls:              # advice.advisor=human: keys or a gamepad stick per action dimension
  - {name: torque, minus: left, plus: right, rest: 0.0, axis: 0, minus_label: clockwise, plus_label: anticlockwise}
