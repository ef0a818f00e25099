"""The advice side of a run: when to ask, who answers, what counts, what is kept.

- `pipeline`: `Advice`, one step's advice for E seeds (rule -> advice cap -> advisor -> min gap -> B_h) and its counts;
- `rules`: `QueryRule` and the built-in query rules (registered by `advice.query_rule` name in qdp.plugins), built from
  `gates`, the pure tensor functions;
- `advisors`: the advisor protocol, the policy advisor and the noise models (delay, noise, epsilon, abstain);
- `backends`: which advisor answers (`advice.advisor`, registered in qdp.plugins: expert/subexpert files, a person,
  a replay, a clone, a plugin's);
- `person`: a person at a window (pygame); `log`: the person's advice log, its replay and its behaviour clone.
"""
