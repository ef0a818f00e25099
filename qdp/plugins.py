"""The registry of the parts a run is made of: query rules (`advice.query_rule`), advisors (`advice.advisor`) and
methods (`method`, a named config delta over the other two). The built-in parts are registered here by the same calls a
plugin uses; a package adds its own either by calling `register_rule` / `register_advisor` / `register_method` at
import, or, so that `qdp train`, `qdp keys` and the Snakemake DAG find it with no import by hand, through an entry
point in one of the groups `qdp.rules`, `qdp.advisors`, `qdp.methods` (the entry point's name is the part's name,
its object the rule class, the advisor class or the method's delta dict). docs/plugins.md shows a whole plugin.

A part's own settings (`Setting`) are config keys `plugin.<name>.<setting>`: typed, with defaults and descriptions,
listed by `qdp keys`, checked like the built-in keys, and saved in the run's record. The built-in rules and advisors
read their settings from the `advice.*` keys instead (every shipped run's record names them so).

A target may be given as the object or as ``"module:attribute"``, imported on first use (so that listing the parts
imports no torch).
"""

from __future__ import annotations

import dataclasses
import importlib
import re
import sys
from dataclasses import dataclass, field
from importlib.metadata import entry_points

from qdp.aliases import ALIASES
from qdp.errors import ConfigError

KINDS = {"rule": "qdp.rules", "advisor": "qdp.advisors", "method": "qdp.methods"}
"""Kind of part -> the entry-point group a package declares it in."""


@dataclass(frozen=True)
class Setting:
    """One setting of a plugin part: `plugin.<part>.<name>` in the config. `type` defaults to the default's type
    (give it where the default is None); a value outside `choices` or [minimum, maximum] is a ConfigError."""

    default: object
    doc: str
    type: type | None = None
    choices: tuple | None = None
    minimum: float | None = None
    maximum: float | None = None

    @property
    def kind(self) -> type:
        return self.type or type(self.default)

    def check(self, key: str, value):
        """`value` (typed, or a string from `--set`) as this setting's type, or a ConfigError naming `key`."""
        from qdp.overrides import coerce

        typed = None if value is None and self.default is None else coerce(key, value, self.kind)
        if isinstance(typed, float) and typed != typed or typed in (float("inf"), float("-inf")):
            raise ConfigError(f"config key '{key}' must be a finite number, got {typed}")
        if self.choices is not None and typed not in self.choices:
            raise ConfigError(f"config key '{key}' must be one of {', '.join(map(str, self.choices))}, got {typed!r}")
        if typed is not None and ((self.minimum is not None and typed < self.minimum)
                                  or (self.maximum is not None and typed > self.maximum)):
            raise ConfigError(f"config key '{key}' must be in [{self.minimum}, {self.maximum}], got {typed!r}")
        return typed


@dataclass(frozen=True)
class Part:
    """A registered part: its kind, name, target (the object, or "module:attribute" until first use), one line of
    doc, where it came from, and (methods) the display label."""

    kind: str
    name: str
    target: object
    doc: str = ""
    origin: str = "qdp"
    label: str | None = None
    meta: dict = field(default_factory=dict, compare=False)
    _resolved: list = field(default_factory=list, compare=False, repr=False)

    def load(self):
        """The target object (imported once if it was given as a string)."""
        if not self._resolved:
            target = self.target
            if isinstance(target, str):
                module, _, attribute = target.partition(":")
                try:
                    target = getattr(importlib.import_module(module), attribute)
                except (ImportError, AttributeError) as exc:
                    raise ConfigError(f"{self.kind} '{self.name}' ({self.origin}) points at {self.target}, which "
                                      f"does not import: {exc}") from exc
            self._resolved.append(target)
        return self._resolved[0]

    @property
    def expert_file(self) -> str | None:
        """An advisor's default file under experts/<task>/ (the DAG pretrains it; None: it reads none)."""
        if "expert_file" in self.meta:
            return self.meta["expert_file"]
        return getattr(self.load(), "expert_file", None)

    @property
    def settings(self) -> dict[str, Setting]:
        """The part's own settings (methods have none; the built-in parts read `advice.*` keys and declare none
        here, so that resolving a config imports no torch)."""
        if self.kind == "method":
            return {}
        if "settings" in self.meta:
            return dict(self.meta["settings"])
        return dict(getattr(self.load(), "settings", {}) or {})


_PARTS: dict[str, dict[str, Part]] = {kind: {} for kind in KINDS}
_entry_points_loaded = False


def _register(kind: str, name: str, target, doc: str = "", origin: str | None = None, label: str | None = None,
              replace: bool = False, **meta) -> Part:
    if not isinstance(name, str) or not name or any(c in name for c in " .=,") or name == "never":
        raise ConfigError(f"a {kind}'s name must be a word without spaces, dots, '=' or ',' (and not 'never'), "
                          f"got {name!r}")
    known = _PARTS[kind].get(name)
    if known is not None and not replace:
        if known.target is target:
            return known  # the same registration twice (a module imported again): nothing changes
        raise ConfigError(f"{kind} '{name}' is registered already (by {known.origin}); pass replace=True to "
                          "replace it on purpose")
    clash = [k for k in KINDS if k != kind and k != "method" and kind != "method" and name in _PARTS[k]]
    if clash:
        raise ConfigError(f"'{name}' is the name of a {clash[0]} already: a rule and an advisor share the "
                          "`plugin.<name>.*` keys, so their names must differ")
    origin = origin or _caller_module()
    part = Part(kind, name, target, doc or _first_line(target), origin, label, meta)
    _PARTS[kind][name] = part
    return part


def register_rule(name: str, rule=None, *, doc: str = "", replace: bool = False):
    """Register a query rule (a `qdp.engine.advice.rules.QueryRule` subclass, or "module:Class") as
    `advice.query_rule=<name>`. Without `rule`, a class decorator."""
    if rule is None:
        return lambda cls: (_register("rule", name, cls, doc, replace=replace), cls)[1]
    _register("rule", name, rule, doc, replace=replace)
    return rule


def register_advisor(name: str, advisor=None, *, doc: str = "", replace: bool = False):
    """Register an advisor as `advice.advisor=<name>`: a class (or "module:Class") whose classmethod
    `create(context)` (qdp.engine.advice.backends `AdvisorContext`) returns the `Advisor` that answers, or a policy
    (an `Actor`, or any module mapping obs (E, obs_dim) to actions in [-1, 1]); class attributes: `settings` and
    `expert_file` (the file under experts/<task>/ it reads by default, which the DAG then pretrains; None: none).
    Without `advisor`, a class decorator."""
    if advisor is None:
        return lambda cls: (_register("advisor", name, cls, doc, replace=replace), cls)[1]
    _register("advisor", name, advisor, doc, replace=replace)
    return advisor


def register_method(name: str, delta: dict[str, object], *, label: str | None = None, doc: str = "",
                    replace: bool = False) -> None:
    """Register a method: `delta` maps config keys to values over the defaults (e.g. {"advice.query_rule": "aim",
    "advice.advisor": "expert", "advice.advantage_loss": True}); `label` is its name in figures and reports."""
    if not isinstance(delta, dict) or not all(isinstance(k, str) for k in delta):
        raise ConfigError(f"method '{name}': its delta must be a dict of config keys to values, got {delta!r}")
    if "method" in delta:
        raise ConfigError(f"method '{name}': a delta can not set 'method' itself")
    _register("method", name, {ALIASES.get(k, k): v for k, v in delta.items()}, doc, label=label or name,
              replace=replace)  # (a key by an old name, e.g. advice.gate, is kept under today's)


def parts(kind: str) -> dict[str, Part]:
    """The registered parts of `kind` ("rule", "advisor", "method") by name, the entry points' included."""
    load_entry_points()
    return dict(_PARTS[kind])


def get(kind: str, name: str) -> Part:
    """The part `name` of `kind`, or a ConfigError listing the known ones."""
    known = parts(kind)
    if name not in known:
        what = {"rule": "query rule", "advisor": "advisor", "method": "method"}[kind]
        raise ConfigError(f"unknown {what} '{name}'; known {what}s: {', '.join(known)} (a plugin's part is found "
                          f"through its package's '{KINDS[kind]}' entry point, or registered with "
                          f"qdp.register_{kind})")
    return known[name]


def methods() -> dict[str, dict[str, object]]:
    """Each registered method's delta, by name."""
    return {name: part.target for name, part in parts("method").items()}


def method_labels() -> dict[str, str]:
    """Each registered method's display label, by name."""
    return {name: part.label for name, part in parts("method").items()}


def setting_keys() -> dict[str, Setting]:
    """Every plugin setting as its config key `plugin.<part>.<setting>`."""
    return {f"plugin.{p.name}.{s}": setting for kind in ("rule", "advisor") for p in parts(kind).values()
            for s, setting in p.settings.items()}


def load_entry_points() -> None:
    """Register the parts that installed packages declare in the `qdp.*` entry-point groups (once a process)."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for kind, group in KINDS.items():
        for ep in entry_points(group=group):
            origin = f"entry point {ep.name} = {ep.value} ({ep.dist.name if ep.dist else 'unknown package'})"
            try:
                if kind == "method":  # a method's delta is needed to resolve a config: read now
                    delta = dict(ep.load())
                    label = delta.pop("label", None)
                    _register(kind, ep.name, delta, origin=origin, label=label or ep.name)
                else:  # a rule's or advisor's class: imported on first use (Part.load names it if it fails)
                    _register(kind, ep.name, ep.value, origin=origin)
            except Exception as exc:  # a broken plugin, or a name taken (the first one stays): said, left out
                print(f"qdp: warning: {kind} plugin {origin} left out ({type(exc).__name__}: {exc})",
                      file=sys.stderr)


def first_sentence(doc: str | None, limit: int = 100) -> str:
    """The first sentence of a docstring, on one line (cut at `limit` characters)."""
    text = " ".join((doc or "").split())
    head = re.split(r"\.\s+(?=[A-Z`])", text)[0].rstrip(".")
    return head if len(head) <= limit else head[:limit - 1].rstrip() + "…"


def _first_line(target) -> str:
    return "" if isinstance(target, (str, dict)) else first_sentence(getattr(target, "__doc__", ""))


def _caller_module() -> str:
    """The module that called register_*: "qdp" for the harness's own parts."""
    name = sys._getframe(3).f_globals.get("__name__", "?")
    return "qdp" if name == "qdp" or name.startswith("qdp.") else name


def plugin_settings(part: Part, given: dict[str, object]) -> dict[str, object]:
    """A part's settings with the user's values (`given`: setting -> value) over its defaults, each checked."""
    own = part.settings
    out = {}
    for name, setting in own.items():
        key = f"plugin.{part.name}.{name}"
        out[name] = setting.check(key, given[name]) if name in given else setting.default
    return out


def settings_view(values: dict[str, object]):
    """A frozen attribute view of a part's settings (``settings.delta``)."""
    cls = dataclasses.make_dataclass("Settings", list(values), frozen=True)
    return cls(**values)


# The built-in parts, by the same calls a plugin makes (their classes are imported on first use).
for _name, _cls in (("qdp", "QDPRule"), ("bernoulli", "BernoulliRule"), ("always", "AlwaysRule"),
                    ("novelty", "NoveltyRule"), ("risk", "RiskRule"), ("hysteresis", "HysteresisRule")):
    _register("rule", _name, f"qdp.engine.advice.rules:{_cls}", origin="qdp", settings={})
for _name, _cls in (("expert", "ExpertAdvisor"), ("subexpert", "ExpertAdvisor"), ("human", "PersonBackend"),
                    ("replay", "ReplayBackend"), ("clone", "CloneBackend")):
    _register("advisor", _name, f"qdp.engine.advice.backends:{_cls}", origin="qdp", settings={},
              expert_file=f"{_name}.pt" if _cls == "ExpertAdvisor" else None)
register_method("td3", {"advice.query_rule": "never", "advice.advantage_loss": False}, label="TD3")
register_method("phrl", {"advice.query_rule": "bernoulli", "advice.advisor": "expert", "advice.advantage_loss": False},
                label="PHRL")
register_method("qdp-hrl", {"advice.query_rule": "qdp", "advice.advisor": "expert", "advice.advantage_loss": True},
                label="QDP-HRL")
register_method("qdp-subhrl", {"advice.query_rule": "qdp", "advice.advisor": "subexpert",
                                "advice.advantage_loss": True},
                label="QDP-subHRL")
