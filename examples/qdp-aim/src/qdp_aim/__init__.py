"""An example plugin for qdp, installed beside it and imported by nothing in qdp: the AIM query rule (`aim`), a
Stable-Baselines3 advisor (`sb3`) and a method that uses the rule like QDP-HRL uses QDP (`aim-hrl`). The entry
points in pyproject.toml register them."""

AIM_HRL = {"advice.query_rule": "aim", "advice.advisor": "expert", "advice.advantage_loss": True, "label": "AIM-HRL"}
"""The method `aim-hrl`: QDP-HRL with AIM's rule in place of QDP's (`label`: its name in figures and reports)."""
