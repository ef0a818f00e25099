# The second confirmation's one claim (config/confirm2.yaml, docs/replication.md "Paired by seed"), fixed before any
# of its runs: the paper's Fig. 4 claim on Pendulum, judged by paper_claims.yaml's rules with `paired: true` (seed by
# seed: an exact sign-flip test of the mean difference in the first-crossing episode, Monte Carlo beyond 50000 sign
# patterns, and the 95% t interval of the per-seed differences; a seed censored on either side leaves the reading
# undecided), on seeds 20-49 alone.
- {id: pendulum_faster_confirm2, task: pendulum, source: "Fig. 4", kind: less, metric: convergence, method: qdp-hrl, versus: td3, paired: true,
   text: "QDP-HRL converges faster than TD3 (Pendulum, fresh seeds 20-49, paired by seed)"}
