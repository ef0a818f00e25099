"""Run configuration: frozen dataclasses, one docstring per field, and the method deltas.

Every reading of the paper that SPEC.md fixes is a field here. A method (``td3``, ``phrl``,
``qdp-hrl``, ``qdp-subhrl``) is a small dict of overrides on top of the defaults, never a subclass,
so an ablation can not drift from the method it ablates.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field, fields

from qdp.errors import ConfigError

EXECUTION = {"execution": True}
"""Field metadata of the keys that change how fast a run goes, not what it computes: a checkpoint resumes
under other values of them (`execution_keys`, `config_differences`)."""


@dataclass(frozen=True)
class TD3Config:
    """TD3 hyper-parameters (paper Table I, SPEC §3)."""

    hidden: int = 256
    """Width of both hidden layers of the actor and of each critic."""
    actor_lr: float = 1e-4
    """Adam learning rate of the actor."""
    critic_lr: float = 1e-4
    """Adam learning rate of the twin critics."""
    batch_size: int = 256
    """Mini-batch size for B and for B_h."""
    gamma: float = 0.99
    """Discount factor."""
    tau: float = 0.005
    """Polyak factor of the target networks."""
    policy_delay: int = 2
    """Actor and target updates happen every `policy_delay` critic updates."""
    target_noise: float = 0.2
    """Std of the target-policy smoothing noise sigma' (normalised action units)."""
    target_noise_clip: float = 0.5
    """Clip c of the target-policy smoothing noise."""
    buffer_size: int = 1_000_000
    """Capacity of the replay buffer B per seed (capped at the run's total steps)."""
    learning_starts_episodes: float = 2.0
    """Updates start after this many times the task's max episode steps."""
    exploration_sigma: float = 0.4
    """Initial std of the Gaussian exploration noise (normalised action units)."""
    exploration_decay: float = 0.998
    """Factor applied to sigma every `exploration_decay_every` env steps."""
    exploration_decay_every: int = 2000
    """Env steps between two sigma decays."""
    hidden_dtype: str = "bfloat16"
    """Precision of the hidden x hidden matmuls: bfloat16 (AMX/tensor cores; the fast default, learning-checked in
    docs/performance.md) or float32 (with `compile` false: the eager path, bit-for-bit reproducible)."""
    compile: bool = field(default=True, metadata=EXECUTION)
    """Run each update as one torch.compile'd function (same arithmetic up to rounding; ~40 s of compiling per
    process the first time, a few seconds from inductor's cache). Without a C++ compiler on CPU the run falls
    back to the eager update and says so."""
    compile_chunk: int = field(default=0, metadata=EXECUTION)
    """With `compile`: seeds per compiled call (0: the fastest measured on CPU, up to 2 seeds per call in float32
    and 4 in bfloat16 in calls of even size; all seeds on other devices)."""


@dataclass(frozen=True)
class AdviceConfig:
    """When to ask for advice, who answers, and how advice enters the critic (SPEC §4)."""

    gate: str = "never"
    """Query rule (the `QUERY_RULES` table, qdp/engine/advice.py): `never` (TD3), `bernoulli` (PHRL), `qdp` (paper
    eq. 6-8); `always` (every step the return gate is open), `novelty` (|Q1 - Q2| in the top `target_rate` of the
    last `rule_window` steps), `risk` (min(Q1, Q2) of the agent's action in the bottom `target_rate`),
    `hysteresis` (start on novelty's threshold, stop below the top-`stop_rate` threshold)."""
    advisor: str = "expert"
    """Who answers: `expert` or `subexpert` (a pretrained policy), `human` (a person at a window, one seed),
    `replay` (a recorded person's answers, `advice_log`), `clone` (a policy fitted to them)."""
    advice_log: str | None = None
    """With `replay` or `clone`: the advice_log.csv that a human run wrote."""
    human_timeout: float = 10.0
    """With `human`, pace `pause`: seconds the env waits for an answer; none in time = abstain."""
    human_pace: str = "pause"
    """With `human`: `pause` (the env waits at each prompt) or `realtime` (it runs at `human_fps` while the
    person watches; a prompt takes what the person holds at that moment)."""
    human_fps: float = 30.0
    """With `human`, pace `realtime`: env steps per second."""
    bernoulli_p: float = 0.2
    """Probability of asking each step under the `bernoulli` gate."""
    advice_budget: int | None = None
    """Most advice one seed takes over the run (None: no limit); phrl-matched's cap (docs/deviations.md)."""
    target_rate: float = 0.07
    """`novelty`, `risk`, `hysteresis`: the share of steps whose score passes the online threshold (0.07: about
    QDP's own ask rate in the replication)."""
    stop_rate: float = 0.3
    """`hysteresis`: a seed asking goes on while its score stays in the top `stop_rate` of the window
    (>= target_rate)."""
    rule_window: int = 1000
    """`novelty`, `risk`, `hysteresis`: how many recent steps' scores set the threshold."""
    queue_len: int = 15
    """Length n of the sliding window Que of recent disagreements (Table I)."""
    queue_prefill: int = 0
    """Number of zeros the queue starts with (the authors' code used 10)."""
    disagreement_abs: bool = False
    """Use |Q1 - Q2| instead of the signed Q1 - Q2 of eq. 6."""
    return_gate: float | None = None
    """I_R; None takes the task card's value (R_max / t_h or its given I_R)."""
    return_average: str = "ema"
    """R_episode: `ema` (R <- 0.9 R + 0.1 G) or `last` (last completed return)."""
    return_ema: float = 0.9
    """Weight of the old value in the R_episode moving average."""
    advice_min_gap: float = 0.0
    """Advice counts only if mean |a_h - a| exceeds this (the authors' code: 0.2)."""
    advantage_loss: bool = False
    """Add the advantage loss of eq. 9 to the critic update."""
    advantage_weight: float = 0.1
    """lambda, the weight of the advantage loss."""
    advantage_clamp: float | None = None
    """Clamp each per-sample advantage to [-c, c] (None: no clamp)."""
    advantage_critics: str = "q1"
    """Which critics the advantage loss pushes: `q1` (paper text) or `both` (authors' code)."""
    advisor_noise: float = 0.0
    """Std of Gaussian noise added to the advisor's action (noise model)."""
    advisor_epsilon: float = 0.0
    """Probability that the advisor answers with a uniformly random action."""
    advisor_abstain: float = 0.0
    """Probability that the advisor gives no advice when asked."""
    advisor_delay: int = 0
    """Delay noise model: the advisor answers for the state this many steps earlier in the episode (a person who
    reacts late); in an episode's first `advisor_delay` steps it abstains."""


@dataclass(frozen=True)
class RunConfig:
    """One training run: a task, a method, seeds and budgets."""

    task: str = "pendulum"
    """Task card id (see `qdp tasks`)."""
    method: str = "td3"
    """Method id: td3, phrl, qdp-hrl or qdp-subhrl."""
    seeds: tuple[int, ...] = (0,)
    """Seeds trained together in one process, batched."""
    total_steps: int = 10_000
    """Environment steps per seed."""
    eval_every: int = 5000
    """Env steps between deterministic evaluations (0: only at the end)."""
    eval_episodes: int = 10
    """Episodes per deterministic evaluation."""
    device: str = "cpu"
    """Torch device."""
    threads: int = field(default=1, metadata=EXECUTION)
    """torch.set_num_threads: 1 keeps a run at its fair share when other jobs share the cores (two threads
    collapse to 0.05-0.14 of their rate beside busy processes, docs/performance.md "Shared cores"); 0 takes
    torch's default (all cores: ~1.3x faster on an otherwise idle 2-core machine)."""
    rng_chunk: int = 256
    """Steps of random numbers drawn per seed at a time (speed; a different value draws other numbers)."""
    td3: TD3Config = field(default_factory=TD3Config)
    """TD3 hyper-parameters."""
    advice: AdviceConfig = field(default_factory=AdviceConfig)
    """Advice settings."""


METHODS: dict[str, dict[str, object]] = {
    "td3": {"advice.gate": "never", "advice.advantage_loss": False},
    "phrl": {"advice.gate": "bernoulli", "advice.advisor": "expert", "advice.advantage_loss": False},
    "qdp-hrl": {"advice.gate": "qdp", "advice.advisor": "expert", "advice.advantage_loss": True},
    "qdp-subhrl": {"advice.gate": "qdp", "advice.advisor": "subexpert", "advice.advantage_loss": True},
}
"""Each method as a delta over the defaults (SPEC §4)."""

_CHOICES = {
    "advice.gate": ("never", "bernoulli", "qdp", "always", "novelty", "risk", "hysteresis"),
    "advice.advisor": ("expert", "subexpert", "human", "replay", "clone"),
    "advice.human_pace": ("pause", "realtime"),
    "advice.return_average": ("ema", "last"),
    "advice.advantage_critics": ("q1", "both"),
    "td3.hidden_dtype": ("float32", "bfloat16"),
}


def field_docs(cls, prefix: str = "") -> dict[str, str]:
    """The docstring under each field of a config dataclass (nested ones as dotted keys)."""
    import ast
    import inspect

    body = ast.parse(inspect.getsource(cls)).body[0].body
    out = {}
    for node, doc in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant):
            out[prefix + node.target.id] = doc.value.value
    for name, tp in _field_types(cls).items():
        if dataclasses.is_dataclass(tp):
            out |= field_docs(tp, f"{prefix}{name}.")
    return out


def _field_types(cls) -> dict[str, object]:
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in fields(cls)}


def flat_keys(cls=RunConfig, prefix: str = "") -> dict[str, object]:
    """All settable dotted keys of a config class, mapped to their type."""
    out: dict[str, object] = {}
    for name, tp in _field_types(cls).items():
        if dataclasses.is_dataclass(tp):
            out.update(flat_keys(tp, f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = tp
    return out


def _coerce(key: str, value, tp):
    """Convert `value` (a string from the command line or a YAML scalar) to type `tp`."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)) and type(None) in args:
        if value is None or (isinstance(value, str) and value.lower() in ("none", "null")):
            return None
        (tp,) = [a for a in args if a is not type(None)]
    if origin is tuple:
        items = value.split(",") if isinstance(value, str) else list(value)
        return tuple(_coerce(key, v, args[0]) for v in items)
    try:
        if tp is bool:
            if isinstance(value, bool):
                return value
            if str(value).lower() in ("true", "1", "yes"):
                return True
            if str(value).lower() in ("false", "0", "no"):
                return False
            raise ValueError
        if tp is int:
            if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
                raise ValueError
            return int(float(value)) if isinstance(value, str) and "e" in value.lower() else int(value)
        if tp is float:
            if isinstance(value, bool):
                raise ValueError
            return float(value)
        if tp is str:
            if not isinstance(value, str):
                raise ValueError
            return value
    except (TypeError, ValueError):
        raise ConfigError(f"config key '{key}' expects {tp.__name__}, got {value!r}") from None
    raise ConfigError(f"config key '{key}' has an unsupported type {tp}")


def _nest(flat: dict[str, object]) -> dict[str, object]:
    nested: dict[str, dict] = {}
    for key, value in flat.items():
        head, _, rest = key.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            nested[head] = value
    return nested


def _build(cls, values: dict[str, object]):
    kwargs = {}
    for name, tp in _field_types(cls).items():
        if name in values:
            kwargs[name] = _build(tp, values[name]) if dataclasses.is_dataclass(tp) else values[name]
    return cls(**kwargs)


def make_config(overrides: dict[str, object] | None = None) -> RunConfig:
    """Resolve a RunConfig: defaults, then the method's delta, then the user's overrides.

    `overrides` maps dotted keys (``advice.queue_prefill``) to values, either typed or strings.
    Unknown keys, wrong types and invalid choices raise ConfigError naming the key.
    """
    overrides = dict(overrides or {})
    known = flat_keys()
    for key in overrides:
        if key not in known:
            close = [k for k in known if k.split(".")[-1] == key.split(".")[-1]]
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"unknown config key '{key}'{hint}; see `qdp keys`")
    method = str(overrides.get("method", RunConfig.method))
    if method not in METHODS:
        raise ConfigError(f"unknown method '{method}'; known methods: {', '.join(METHODS)}")
    merged = {**METHODS[method], **overrides}
    typed = {key: _coerce(key, value, known[key]) for key, value in merged.items()}
    for key, choices in _CHOICES.items():
        if key in typed and typed[key] not in choices:
            raise ConfigError(f"config key '{key}' must be one of {', '.join(choices)}, got {typed[key]!r}")
    config = _build(RunConfig, _nest(typed))
    validate(config)
    return config


def validate(config: RunConfig) -> None:
    """Range checks that types alone do not catch."""
    checks = [
        ("total_steps", config.total_steps > 0, "must be > 0"),
        ("seeds", len(config.seeds) > 0, "needs at least one seed"),
        ("seeds", len(set(config.seeds)) == len(config.seeds), "must not repeat a seed"),
        ("eval_episodes", config.eval_episodes > 0, "must be > 0"),
        ("eval_every", config.eval_every >= 0, "must be >= 0"),
        ("rng_chunk", config.rng_chunk > 0, "must be > 0"),
        ("threads", config.threads >= 0, "must be >= 0 (0: torch's default)"),
        ("td3.hidden", config.td3.hidden > 0, "must be > 0"),
        ("td3.actor_lr", config.td3.actor_lr > 0, "must be > 0"),
        ("td3.critic_lr", config.td3.critic_lr > 0, "must be > 0"),
        ("td3.buffer_size", config.td3.buffer_size > 0, "must be > 0"),
        ("td3.target_noise", config.td3.target_noise >= 0, "must be >= 0"),
        ("td3.target_noise_clip", config.td3.target_noise_clip >= 0, "must be >= 0"),
        ("td3.learning_starts_episodes", config.td3.learning_starts_episodes >= 0, "must be >= 0"),
        ("td3.exploration_sigma", config.td3.exploration_sigma >= 0, "must be >= 0"),
        ("td3.exploration_decay", 0.0 < config.td3.exploration_decay <= 1.0, "must be in (0, 1]"),
        ("td3.exploration_decay_every", config.td3.exploration_decay_every > 0, "must be > 0"),
        ("advice.advantage_weight", config.advice.advantage_weight >= 0, "must be >= 0"),
        ("advice.advice_min_gap", config.advice.advice_min_gap >= 0, "must be >= 0"),
        ("advice.advisor_noise", config.advice.advisor_noise >= 0, "must be >= 0"),
        ("td3.batch_size", config.td3.batch_size > 0, "must be > 0"),
        ("td3.policy_delay", config.td3.policy_delay > 0, "must be > 0"),
        ("td3.gamma", 0.0 <= config.td3.gamma <= 1.0, "must be in [0, 1]"),
        ("td3.tau", 0.0 < config.td3.tau <= 1.0, "must be in (0, 1]"),
        ("td3.compile_chunk", config.td3.compile_chunk >= 0, "must be >= 0 (0: chosen by device)"),
        ("advice.queue_len", config.advice.queue_len > 0, "must be > 0"),
        ("advice.queue_prefill", 0 <= config.advice.queue_prefill <= config.advice.queue_len,
         "must be in [0, queue_len]"),
        ("advice.bernoulli_p", 0.0 <= config.advice.bernoulli_p <= 1.0, "must be in [0, 1]"),
        ("advice.target_rate", 0.0 < config.advice.target_rate <= 1.0, "must be in (0, 1]"),
        ("advice.stop_rate", config.advice.target_rate <= config.advice.stop_rate <= 1.0,
         "must be in [target_rate, 1]"),
        ("advice.rule_window", config.advice.rule_window > 0, "must be > 0"),
        ("advice.advisor_epsilon", 0.0 <= config.advice.advisor_epsilon <= 1.0, "must be in [0, 1]"),
        ("advice.advisor_abstain", 0.0 <= config.advice.advisor_abstain <= 1.0, "must be in [0, 1]"),
        ("advice.return_ema", 0.0 <= config.advice.return_ema < 1.0, "must be in [0, 1)"),
    ]
    clamp = config.advice.advantage_clamp
    budget = config.advice.advice_budget
    checks.append(("advice.advice_budget", budget is None or budget >= 0, "must be >= 0 or none"))
    checks.append(("advice.advantage_clamp", clamp is None or clamp > 0, "must be > 0 or none"))
    advice = config.advice
    checks += [
        ("advice.advisor_delay", advice.advisor_delay >= 0, "must be >= 0"),
        ("advice.human_timeout", advice.human_timeout > 0, "must be > 0 (seconds)"),
        ("advice.human_fps", advice.human_fps > 0, "must be > 0"),
        ("advice.advisor", advice.advisor not in ("human", "replay") or len(config.seeds) == 1,
         f"= {advice.advisor} advises one seed; got seeds {config.seeds} (give one seed)"),
        ("advice.advice_log", advice.advisor not in ("replay", "clone") or advice.advice_log is not None,
         f"is needed with advice.advisor={advice.advisor}: the advice_log.csv a human run wrote"),
    ]
    for key, ok, message in checks:
        if not ok:
            raise ConfigError(f"config key '{key}' {message}")
    if config.device != "cpu":
        _check_device(config.device)


def _check_device(name: str) -> None:
    """A device torch knows and this machine has (torch is imported only for a device other than cpu)."""
    import torch

    try:
        device = torch.device(name)
    except RuntimeError:
        raise ConfigError(f"device '{name}' is not a torch device (e.g. cpu, cuda, cuda:1)") from None
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ConfigError(f"device '{name}': this machine has no CUDA device (torch {torch.__version__})")
    if device.type == "cuda" and device.index is not None and device.index >= torch.cuda.device_count():
        raise ConfigError(f"device '{name}': this machine has {torch.cuda.device_count()} CUDA device(s)")


def to_dict(config: RunConfig) -> dict:
    """A JSON-ready nested dict of the config."""
    return dataclasses.asdict(config)


def config_hash(config: dict) -> str:
    """SHA-256 of a `to_dict` config as canonical JSON (sorted keys): equal configs, equal hashes."""
    import hashlib
    import json

    return hashlib.sha256(json.dumps(config, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def execution_keys(cls=RunConfig, prefix: str = "") -> frozenset[str]:
    """The dotted keys whose fields carry the EXECUTION metadata."""
    out = set()
    for f in fields(cls):
        tp = _field_types(cls)[f.name]
        if dataclasses.is_dataclass(tp):
            out |= execution_keys(tp, f"{prefix}{f.name}.")
        elif f.metadata.get("execution"):
            out.add(prefix + f.name)
    return frozenset(out)


def config_differences(saved: dict, ours: dict) -> list[str]:
    """Dotted keys whose values differ between two `to_dict` configs, leaving out the execution keys.

    A key missing from `saved` (a field added since it was written) counts as different unless ours holds its
    default (the code before the field computed what the default computes) or it is an execution key.
    """
    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            out |= flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
        return out

    a, b, skip = flat(saved), flat(ours), execution_keys()
    defaults = flat(to_dict(RunConfig()))
    missing = object()
    return sorted(k for k in a.keys() | b.keys()
                  if k not in skip and a.get(k, missing) != b.get(k, missing)
                  and not (k not in a and k in defaults and b.get(k, missing) == defaults[k]))


def parse_sets(pairs: list[str]) -> dict[str, str]:
    """Turn ``["advice.queue_prefill=10", ...]`` into a dict, naming a malformed item."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set expects key=value, got '{pair}'")
        out[key.strip()] = value.strip()
    return out
