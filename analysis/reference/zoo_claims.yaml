# The query-rule zoo's claims (config/zoo.yaml, docs/zoo.md): for each rule, does it beat random asking that spends
# the same advice? The verdict rules are paper_claims.yaml's (its header). Each pair is first checked to spend the
# same (within 10%: random@<rule> is matched to <rule>'s mean advice and capped there; `check: true`, a design
# check, said apart from the findings), then compared on the final
# score (read first off the training curve), paired by seed (`paired: true`: every method runs seed s from the same
# initial weights on the same reset seeds, and on Pendulum the seed sets most of a final score; pre-registered
# 2026-12-21 before any random@ cell was read, docs/zoo.md). Tasks not in a profile say "not run".
# `always` has no pair (removed 2026-12-22, before any `always` cell had run): random asking matched to it gets
# p = A / G = 1 (it asks on every gate-open step, so its advice A is its gate-open steps G, qdp/study/matching.py)
# and is `always` capped at always's mean advice, not random timing: a comparison null by construction.

- {id: pendulum_qdp_hrl_spends, task: pendulum, source: extension, check: true, kind: close, metric: advice_total, method: random@qdp-hrl, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "random@qdp-hrl spends qdp-hrl's advice, within 10% (pendulum)"}
- {id: pendulum_qdp_hrl_beats_random, task: pendulum, source: extension, kind: more, metric: final_score, paired: true, method: qdp-hrl, versus: random@qdp-hrl,
   text: "At equal advice, qdp-hrl ends with a higher score than random asking (pendulum)"}
- {id: pendulum_novelty_spends, task: pendulum, source: extension, check: true, kind: close, metric: advice_total, method: random@novelty, versus: novelty, tolerance: 0.1, relative: true,
   text: "random@novelty spends novelty's advice, within 10% (pendulum)"}
- {id: pendulum_novelty_beats_random, task: pendulum, source: extension, kind: more, metric: final_score, paired: true, method: novelty, versus: random@novelty,
   text: "At equal advice, novelty ends with a higher score than random asking (pendulum)"}
- {id: pendulum_risk_spends, task: pendulum, source: extension, check: true, kind: close, metric: advice_total, method: random@risk, versus: risk, tolerance: 0.1, relative: true,
   text: "random@risk spends risk's advice, within 10% (pendulum)"}
- {id: pendulum_risk_beats_random, task: pendulum, source: extension, kind: more, metric: final_score, paired: true, method: risk, versus: random@risk,
   text: "At equal advice, risk ends with a higher score than random asking (pendulum)"}
- {id: pendulum_hysteresis_spends, task: pendulum, source: extension, check: true, kind: close, metric: advice_total, method: random@hysteresis, versus: hysteresis, tolerance: 0.1, relative: true,
   text: "random@hysteresis spends hysteresis's advice, within 10% (pendulum)"}
- {id: pendulum_hysteresis_beats_random, task: pendulum, source: extension, kind: more, metric: final_score, paired: true, method: hysteresis, versus: random@hysteresis,
   text: "At equal advice, hysteresis ends with a higher score than random asking (pendulum)"}
- {id: lunarlander_qdp_hrl_spends, task: lunarlander, source: extension, check: true, kind: close, metric: advice_total, method: random@qdp-hrl, versus: qdp-hrl, tolerance: 0.1, relative: true,
   text: "random@qdp-hrl spends qdp-hrl's advice, within 10% (lunarlander)"}
- {id: lunarlander_qdp_hrl_beats_random, task: lunarlander, source: extension, kind: more, metric: final_score, paired: true, method: qdp-hrl, versus: random@qdp-hrl,
   text: "At equal advice, qdp-hrl ends with a higher score than random asking (lunarlander)"}
- {id: lunarlander_novelty_spends, task: lunarlander, source: extension, check: true, kind: close, metric: advice_total, method: random@novelty, versus: novelty, tolerance: 0.1, relative: true,
   text: "random@novelty spends novelty's advice, within 10% (lunarlander)"}
- {id: lunarlander_novelty_beats_random, task: lunarlander, source: extension, kind: more, metric: final_score, paired: true, method: novelty, versus: random@novelty,
   text: "At equal advice, novelty ends with a higher score than random asking (lunarlander)"}
- {id: lunarlander_risk_spends, task: lunarlander, source: extension, check: true, kind: close, metric: advice_total, method: random@risk, versus: risk, tolerance: 0.1, relative: true,
   text: "random@risk spends risk's advice, within 10% (lunarlander)"}
- {id: lunarlander_risk_beats_random, task: lunarlander, source: extension, kind: more, metric: final_score, paired: true, method: risk, versus: random@risk,
   text: "At equal advice, risk ends with a higher score than random asking (lunarlander)"}
- {id: lunarlander_hysteresis_spends, task: lunarlander, source: extension, check: true, kind: close, metric: advice_total, method: random@hysteresis, versus: hysteresis, tolerance: 0.1, relative: true,
   text: "random@hysteresis spends hysteresis's advice, within 10% (lunarlander)"}
- {id: lunarlander_hysteresis_beats_random, task: lunarlander, source: extension, kind: more, metric: final_score, paired: true, method: hysteresis, versus: random@hysteresis,
   text: "At equal advice, hysteresis ends with a higher score than random asking (lunarlander)"}
