# The confirmation study's one claim (config/confirm.yaml, docs/replication.md "A confirmation on fresh seeds"),
# fixed before any of its runs: the paper's Fig. 4 claim on Pendulum, judged by paper_claims.yaml's rules with
# `paired: true` (seed by seed: an exact sign-flip test of the mean difference in the first-crossing episode, the
# 95% t interval of the per-seed differences; a seed censored on either side leaves the reading undecided).
- {id: pendulum_faster_confirm, task: pendulum, source: "Fig. 4", kind: less, metric: convergence, method: qdp-hrl, versus: td3, paired: true,
   text: "QDP-HRL converges faster than TD3 (Pendulum, fresh seeds 10-19, paired by seed)"}
