"""QDP-HRL replication harness: a TD3 engine batched over seeds, query rules, advisors and task cards.

The public entry points, importable from `qdp` itself: `train`, `evaluate`, `load_runs`, `load_study`, `export`
(qdp.api; docs/python_api.md) and the plugin registry `register_rule`, `register_advisor`, `register_method` with
`Setting` (qdp.plugins; docs/plugins.md). Each is looked up in its module on first use, so `import qdp` stays light.
"""

__version__ = "0.1.0"

PUBLIC = {"train": "qdp.api", "evaluate": "qdp.api", "load_runs": "qdp.api", "load_study": "qdp.api",
          "export": "qdp.api", "Setting": "qdp.plugins", "register_rule": "qdp.plugins",
          "register_advisor": "qdp.plugins", "register_method": "qdp.plugins"}
"""Each public name -> the module that defines it."""


def __getattr__(name: str):
    if name in PUBLIC:
        import importlib

        return getattr(importlib.import_module(PUBLIC[name]), name)
    raise AttributeError(f"module 'qdp' has no attribute '{name}'")


def __dir__():
    return sorted([*globals(), *PUBLIC])
