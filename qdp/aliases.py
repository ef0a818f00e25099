"""Other names of config keys, in a module of its own (no imports): qdp.config reads them for overrides, records and
checkpoints, qdp.plugins for the method deltas it registers (it is imported by qdp.config, so it cannot import it)."""

RENAMED = {"advice.gate": "advice.query_rule", "advice.advice_budget": "advice.advice_cap"}
"""Keys renamed since runs were first recorded (old name -> today's): a record or a checkpoint that names the old
key reads as today's (qdp.config.upgrade), an override that names it is taken as today's (`ALIASES`)."""
ALIASES = {"advice.rule": "advice.query_rule", **RENAMED}
"""Other names of a key: its old names (`RENAMED`) and `advice.rule`, the query rule's name in the zoo's first
configs."""
