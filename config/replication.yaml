# The measured replication (issue 15; docs/replication.md has the result): the four tasks, the four methods
# of the paper and `phrl-matched` (PHRL spending QDP-HRL's advice; docs/deviations.md), on the fast default
# path, within about 12 hours of a 2-core machine.
#
# Budgets (env steps per seed) and seeds, planned from the fast path's measured rates at one thread beside
# another job (docs/performance.md, learning checks of 2026-12-14: 100k steps of a 3-seed job took TD3
# ~1080 s and QDP-HRL ~1800 s on LunarLander and Walker2d; PHRL and phrl-matched are taken as ~1300 s,
# and a 5-seed job as 1.43x a 3-seed one); the measured hours are in docs/replication.md:
#   pendulum     40k steps = the paper's 200 episodes of 200 steps; 10 seeds in two jobs of 5    planned 1.2 h
#   lunarlander  150k steps: >= 150 episodes for every seed (100k gave 134-173; the paper's QDP-HRL
#                converges by ~120 and stops asking by ~50); 5 seeds                            planned 2.2 h
#   bipedal_hardcore 100k steps (the paper runs millions; this budget decides the suggestion-count
#                claim, Fig. 14, and shows the early curves); 5 seeds                            planned 1.7 h
#   walker2d     450k steps: >= 1250 episodes for every seed (100k gave 470-609 episodes whose length
#                grows as the walker learns; 1.25 x the paper's 1000 for QDP-HRL); 3 seeds       planned 4.6 h
#
# 2026-12-16: the study moved to a machine whose CPU (AMD EPYC, AVX2) has no bfloat16 matmul: the fast
# default's bf16 hidden layers ran at ~1 env step/s there. Every task after Pendulum therefore runs the eager
# float32 path (`set` below; measured on this CPU: LunarLander QDP-HRL, 5 seeds, 1 thread: 28 steps/s eager
# float32 vs 30 compiled float32; two such jobs side by side: 17 steps/s each). Every job must end within one
# 3-hour session (a session may start on a fresh machine, where an unfinished job restarts from zero), and
# the whole study within ~12 hours, so the budgets after Pendulum are cut: LunarLander 100k steps (a 5-seed
# job ~1.6 h; 100k gave 134-173 episodes, the paper's QDP-HRL converges by ~120), hardcore and Walker2d
# re-planned from their measured rates before they start.
# 2026-12-16 (session 9), before either started: LunarLander's first four jobs took 73 (PHRL), 107 (QDP-HRL), 66 (TD3)
# and ~85 (phrl-matched, across a session stop) min, two at a time: this CPU is ~2.3x slower than the one the plan
# above was made on (a 5-seed QDP-HRL job: 17 vs ~39 steps/s beside another job). At that factor a 3-seed
# Walker2d QDP-HRL job runs ~24 steps/s beside another: 250k steps would take ~2.9 h, past a session; 150k
# takes ~1.75 h (about 600-700 episodes per seed, so the Fig. 18 last-advice values of 700-1500 episodes are
# censored, as docs/replication.md says). Hardcore stays at 100k (5 seeds, ~2 h for its QDP-HRL job).
# Pendulum's 50 cells ran before, on the bf16 fast path (commit c340409); docs/deviations.md.
# What these budgets cannot decide (TD3 and PHRL converging at ~250 LunarLander and ~2000-2800 Walker2d
# episodes) docs/replication.md names, with the budget that would.
# Phase two (issue 29, 2026-12-17), planned before it started: LunarLander at 300k steps per seed (the 100k cells of
# phase one had 121-163 episodes, their last 20 episodes ~780-1000 steps long, so 300k gives every seed >= ~320
# episodes even if it hovers to the 1000-step limit from then on; 250k could give ~270), 5 seeds, all five methods;
# Walker2d two more seeds (3, 4) at the shipped 150k, all five methods; Pendulum and hardcore as shipped.
# Speed (docs/performance.md, "Phase two's job shape": scripts/lab/study_speed.py, LunarLander QDP-HRL on this AMD
# EPYC AVX2 CPU, 2026-12-17): compiled float32 at one seed per job, two jobs side by side, gives 163 seed-steps/s
# (83 + 80) against 67-89 for one job of 1-5 seeds; eager float32 is 15-20% slower than compiled at every E. So
# LunarLander runs one seed per job, compiled float32 (`task_set`; the compiled float32 path's learning check is
# docs/performance.md's Pendulum check), two jobs at a time: a job is ~65 min (QDP-HRL) and a lost job costs at most
# that. Walker2d's new seeds run as the shipped ones did (eager float32) in one job of seeds 3-4 (`task_seed_group`:
# groups 0-2 and 3-4, so the shipped job of seeds 0-2 is not planned again); its phrl-matched keeps the shipped
# matched_advice record (matched to QDP-HRL's seeds 0-2; rule match_advice's inputs are `ancient`).
# Planned: LunarLander 25 jobs x 300k steps at ~80 steps/s per job (TD3 and PHRL faster, QDP-HRL ~75) = ~26 job-hours,
# ~13 h of the machine; Walker2d 5 jobs x 2 seeds x 150k at ~45 steps/s per seed (phase one's 3-seed jobs: 24-40)
# = ~9 job-hours, ~4.5 h. Order: LunarLander QDP-HRL, TD3, PHRL; then QDP-subHRL and phrl-matched (its matched
# record from the new QDP-HRL cells); then Walker2d's seeds 3-4. Measured hours: docs/replication.md.
# Measured (qdp status): LunarLander 24.2 job-hours in 25 jobs (per job, beside another: TD3 48-62 min, PHRL 38-50,
# QDP-HRL 81-86, QDP-subHRL 56-71, phrl-matched 37-50), ~12 h of the machine over sessions 15-19 (2026-12-17 to 21),
# 328-483 episodes per seed (every seed >= 300).
# Walker2d seeds 3-4 (one 2-seed job per method, beside another job): TD3 62 min, PHRL 63, QDP-HRL 87,
# QDP-subHRL 87, phrl-matched 74 = 6.2 job-hours (planned ~9), sessions 19-20 (2026-12-21); 619-1139 episodes per seed.
# Phase three (issue 58, 2026-12-24), planned before it started: Walker2d at 10^6 env steps per seed (the paper's
# convergence at ~1000 / ~2000 / ~2800 episodes and advice stop at ~700 / ~1500 episodes need it; the 150k cells of
# phase two had 619-1139 episodes, every seed censored; they leave the tree, kept at commit 745c4fa, see
# docs/replication.md), 5 seeds, QDP-HRL, TD3 and PHRL first, then QDP-subHRL and phrl-matched; hardcore stays at
# 100k until its own plan (what 10^6 steps can decide there is read from the shipped curves first). Path and shape
# (docs/performance.md, "The walker study's job shape": scripts/lab/study_speed.py, Walker2d QDP-HRL on a 2-vCPU AMD
# EPYC with AVX-512 bf16, 2026-12-24): compiled float32, one seed per job, two jobs side by side (268-277 seed-steps/s
# of the machine; 1.24-1.38x the shape of phases one and two, E=3 eager x2, at 3f28134; two-seed jobs no faster).
# float32 because every machine kind runs it at full speed (bf16 would be 30x slower on an AVX2-only CPU and fall
# back to another numeric path); every Walker2d cell of phase three runs this one path; each cell records its CPU.
# Planned at ~135 env steps/s per QDP-HRL job beside another (TD3 and PHRL ~1.45x faster per step, scripts/lab/
# step_cost.py): per seed QDP-HRL ~2.1 h, QDP-subHRL ~2.1 h, TD3 ~1.4 h, PHRL ~1.4 h, phrl-matched ~1.4 h; per method
# 5 seeds: QDP-HRL 10.3, TD3 7.1, PHRL 7.2, QDP-subHRL 10.3, phrl-matched 7.2 job-hours; the first three 24.6
# job-hours = ~12.3 h of the machine, all five ~21 h. A job lost to a fresh machine costs at most ~2.1 h.
# Measured hours (the cells' own wall_time, over the sessions a job spanned; qdp status): QDP-HRL seeds 0-4 4.43, 2.43,
# 2.44, 4.36, 4.35 h (112-128 env steps/s per job beside the other; seeds 0, 3, 4 ran beside report rebuilds, test
# suites and a three-seed job); TD3 seeds 0, 1, 3, 4 2.79, 2.56, 3.24, 3.05 h; PHRL seeds 0, 3, 4 2.99, 2.89, 3.12 h
# (PHRL seed 1 2.09 h as the only job, on two threads: THREADS=2 JOBS=1, ~140 env steps/s):
# TD3 and PHRL took ~2x the plan (88-118 env steps/s per 200k-step block, not ~195). Most likely not TD3's cost: the
# machine's rate moved ~2x between hours. QDP-HRL's seeds 1-2 (side by side, 2026-12-24 13:31-16:08) ran 116-127 per
# block, seeds 3-4 (the same pair, 16:09-21:11) 54-70; where TD3 and QDP-HRL ran side by side (2026-12-25 01:20-02:15)
# TD3 seed 0 made 106 env steps/s and QDP-HRL seed 0 67 (1.59x, the plan's 1.45x). Plan the rest at the slow hours'
# rates: ~90-110 env steps/s for TD3 and PHRL, ~55-70 for QDP-HRL (scripts/lab/curve_blocks.py SEED_FOLDER --block
# 200000 gives a cell's rate per block; docs/lab/journal.md, "Phase three").
# Phase three, hardcore (2026-12-25), planned before it started (docs/lab/journal.md, "Phase three's hardcore plan"):
# BipedalWalker hardcore at 10^6 env steps per seed, the same path and shape as Walker2d's (compiled float32, one
# seed per job), QDP-HRL, TD3 and PHRL first; the 100k cells of phase two leave the tree, kept at commit f3f9a63.
# What 10^6 steps can decide, from the expert's own 300k-step curve: the success rows (TD3 alone passed 300 in 8% of
# its training episodes by 300k, rising); the convergence rows only if QDP-HRL's seeds reach ten successes in a row.
# Planned at Walker2d's measured rates per job beside another (hardcore's own env step is not timed apart: the first
# job measures it): TD3 and PHRL ~2.5-3.1 h per seed (90-110 env steps/s), QDP-HRL ~2.2 h in fast hours and ~4-5 h
# in slow ones (116-127 / 54-70); ~40-48 job-hours for the first three methods (~20-24 h of the machine); a job lost
# to a fresh machine costs at most ~5 h (QDP-HRL in slow hours: more than the ~3 h aimed for; two seeds a job
# would double it, and a job never spans fewer than one seed).
name: replication
tasks: [pendulum, lunarlander, bipedal_hardcore, walker2d]
methods: [td3, phrl, qdp-hrl, qdp-subhrl, phrl-matched]
seeds: [0, 1, 2, 3, 4]
task_seeds:
  pendulum: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  walker2d: [0, 1, 2, 3, 4]
seed_group: 5
task_seed_group: {lunarlander: 1, bipedal_hardcore: 1, walker2d: 1}   # phase three: one seed per job
steps: {pendulum: 40000, lunarlander: 300000, bipedal_hardcore: 1000000, walker2d: 1000000}
eval_every: 10000
eval_episodes: 10
checkpoint_every: 25000     # a resumed job repeats at most ~6 min of training; each checkpoint holds the buffers
experts_dir: experts
pretrain_steps: {pendulum: 40000, lunarlander: 600000, bipedal_hardcore: 300000, walker2d: 1500000}  # the shipped experts' budgets
smoothing_window: 10
set: {td3.hidden_dtype: float32, td3.compile: false}   # eager float32 (see 2026-12-16 above)
task_set:
  lunarlander: {td3.compile: true}                     # phase two: compiled float32 (see 2026-12-17 above)
  walker2d: {td3.compile: true}                        # phase three: compiled float32 (see 2026-12-24 above)
  bipedal_hardcore: {td3.compile: true}                # phase three: compiled float32 (see 2026-12-25 above)
variants:
  phrl-matched: {method: phrl, match_advice: qdp-hrl}
# The pre-registered confirmations of Fig. 4 on fresh Pendulum seeds (config/confirm.yaml, confirm2.yaml): their own
# reports; this one shows their verdicts beside its own (which stay judged on its seeds 0-9).
follow_ups:
  pendulum_faster: [confirm/pendulum_faster_confirm, confirm2/pendulum_faster_confirm2]
