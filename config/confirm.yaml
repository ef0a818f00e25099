# A confirmation of the paper's central claim on Pendulum, pre-registered (docs/replication.md, "A confirmation on
# fresh seeds"): "QDP-HRL converges faster than TD3" (Fig. 4), judged paired by seed on seeds 10-19, which no study
# has run. The replication's seeds 0-9 found QDP-HRL's first crossing 4.1 episodes earlier than TD3's, undecided
# by the unpaired rule (p = 0.095, ~43 seeds to decide) but p = 0.006 paired [1.4, 6.8] episodes: a reading chosen
# after seeing those data, so it decides nothing there; this study tests it on data not yet seen, with the
# replication's Pendulum settings (40k steps = the paper's 200 episodes, 10 seeds, the default compiled path).
# Numeric path: the replication's Pendulum cells ran the default compiled bfloat16 on an AMX CPU; on a CPU without
# native bf16 (this project's machines now) the default falls back to compiled float32, which `set` names so that
# every cell runs it, as the zoo's do. (Amended 2026-12-21 20:20, before any cell of this study had finished: the
# first version, commit 7dd347b, said eager float32, which is what the replication's later tasks ran, not its
# Pendulum; its TD3 job stepped at 14 env steps/s against the compiled path's ~35 and was stopped at 12k steps.)
# One claim, the one decided here (analysis/reference/confirm_claims.yaml): no multiplicity to correct.
name: confirm
tasks: [pendulum]
methods: [td3, qdp-hrl]
seeds: [10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
seed_group: 5
steps: {pendulum: 40000}
eval_every: 10000
eval_episodes: 10
checkpoint_every: 25000
experts_dir: experts
smoothing_window: 10
claims: analysis/reference/confirm_claims.yaml
set: {td3.hidden_dtype: float32}           # compiled float32 (the default's fallback without native bf16)
title: "Does QDP-HRL converge faster than TD3 on Pendulum's fresh seeds 10-19?"
preregistration:
  confirms: replication/pendulum_faster
  fixed: "2026-12-21 19:48 UTC, before any of its runs (numeric path amended 20:15, before any cell finished)"
  commit: 7dd347b
  hypothesis: "QDP-HRL's first crossing of -200 (10-episode moving average) comes earlier than TD3's, seed by seed"
  test: "one-sided exact sign-flip test of the mean paired difference at 5%, decided only where the 95% t interval clears 0 too"
  seeds: "10 fresh seeds (10-19), the replication's count on Pendulum"
