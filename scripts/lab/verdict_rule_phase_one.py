"""The false-"reproduced" rate of phase one's verdict rule (percentile-bootstrap 95% interval of a mean difference
above 0) on null data shaped like the study's, for docs/replication.md "Verdict rules" (the new rule:
tests/test_verdicts.py).

    python scripts/lab/verdict_rule_phase_one.py        # ~1 min
"""
import numpy as np

# the phase-one rule: "reproduced" if the percentile-bootstrap 95% interval of mean(b) - mean(a) lies above 0
rng = np.random.default_rng(0)
shapes = {"normal": lambda r, s: r.normal(0.5, 0.2, s), "skewed": lambda r, s: r.lognormal(0, 1, s),
          "zero-inflated": lambda r, s: np.where(r.random(s) < 0.6, 0.0, r.beta(2, 5, s))}
for n, trials in ((3, 2000), (5, 1000), (10, 500)):
    out = []
    for name, draw in shapes.items():
        hits = 0
        for _ in range(trials):
            a, b = draw(rng, n), draw(rng, n)
            boot = rng.choice(b, (2000, n)).mean(1) - rng.choice(a, (2000, n)).mean(1)
            hits += np.percentile(boot, 2.5) > 0
        out.append(f"{name} {hits / trials:.3f}")
    print(n, "; ".join(out))
