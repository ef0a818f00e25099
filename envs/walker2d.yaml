# Task card (docs/method.md §2). In this project envs/ holds task cards, not conda environments.
# Walker2d terminates when unhealthy (the paper says it has no terminal state; it has).
id: walker2d
make: Walker2d-v5
kwargs: {}
max_episode_steps: 1000
success_threshold: 4000
r_max: 5000                  # I_R = 2500
t_h: 2
wrappers: []
expert_target: 4000
subexpert_target: 2500
paper_episodes: 3500           # §V-E: "3500 episodes are employed"; claims undecided at this length are undecidable at the paper's budget
budgets:
  ci: 3000
  default: 20000             # the early phase (default profile: 60 min for all four tasks)
  paper: 3500000             # 3500 episodes of at most 1000 steps
