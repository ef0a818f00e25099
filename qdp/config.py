"""Run configuration: frozen dataclasses, one docstring per field, the method deltas and `make_config`.

The values' conversion and `--set` parsing are in qdp.overrides, the range checks in qdp.validation, the
comparison of a saved config with ours (resume, completed runs) next to the checkpoint (qdp.engine.checkpoint).

Every reading of the paper that docs/method.md fixes is a field here. A method (``td3``, ``phrl``,
``qdp-hrl``, ``qdp-subhrl``, or one a plugin registers) is a small dict of overrides on top of the defaults, never
a subclass, so an ablation can not drift from the method it ablates; the methods, query rules and advisors are
registered in qdp.plugins, and a plugin part's own settings are the keys `plugin.<part>.<setting>`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from qdp import plugins
from qdp.aliases import ALIASES, RENAMED
from qdp.errors import ConfigError
from qdp.overrides import build, coerce, field_types, nest
from qdp.validation import validate

EXECUTION = {"execution": True}
"""Field metadata of the keys that change how fast a run goes, not what it computes: a checkpoint resumes
under other values of them (qdp.engine.checkpoint `config_differences`)."""


@dataclass(frozen=True)
class TD3Config:
    """TD3 hyper-parameters (paper Table I, docs/method.md §3)."""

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
    """When to ask for advice, who answers, and how advice enters the critic (docs/method.md §4)."""

    query_rule: str = "never"
    """Query rule (registered in qdp.plugins; the built-in ones in qdp/engine/advice/rules.py): `never` (TD3),
    `bernoulli` (PHRL), `qdp` (paper eq. 6-8); `always` (every step the return gate is open), `novelty` (|Q1 - Q2|
    in the top `target_rate` of the last `rule_window` steps), `risk` (min(Q1, Q2) of the agent's action in the
    bottom `target_rate`), `hysteresis` (start on novelty's threshold, stop below the top-`stop_rate` threshold); a
    plugin's rule by its registered name."""
    advisor: str = "expert"
    """Who answers: `expert` or `subexpert` (a pretrained policy), `human` (a person at a window, one seed),
    `replay` (a recorded person's answers, `advice_log`), `clone` (a policy fitted to them); a plugin's advisor by its
    registered name."""
    expert_check: bool = field(default=True, metadata=EXECUTION)
    """With `expert`/`subexpert`: refuse a policy file whose pretraining record (expert.json beside it) flags it: an
    expert not clearly above the random policy, or a sub-optimal expert identical to the expert
    (qdp.expert_check). false: advise with it anyway."""
    advice_log: str | None = None
    """With `replay` or `clone`: the advice_log.csv that a human run wrote."""
    human_timeout: float = 10.0
    """With `human`: seconds a prompt stays open (pause: the env waits; takeover: the banner stays up); none in time
    = abstain."""
    human_pace: str = "pause"
    """With `human`: `pause` (the env waits at each prompt) or `takeover` (the env runs on; holding SHIFT or a stick
    makes the person's action the executed advice while the return gate is open). qdp.engine.advice.person."""
    human_fps: float = 0.0
    """With `human`: env steps per second while the person watches (0: the env's render rate)."""
    human_per_minute: float = 10.0
    """With `human`: the most prompts shown in any 60 s of wall clock (0: no cap); the rule's other prompts are
    `paced` (abstained, logged). qdp.engine.advice.pacing."""
    human_min_gap: int = 100
    """With `human`: the fewest env steps between two prompts shown, and from an episode's start to its first one
    (0: none); LunarLander at its render rate: 2 s of motion."""
    human_break: float = 1.0
    """With `human`: seconds the window shows an episode's end before the next starts (display only); an episode
    that lasted under 5 s on screen rolls into the next without one (no flicker; its return is in the status line)."""
    human_scale: int = 1
    """With `human`: the window's size, a whole multiple of the env's picture (2: twice as large)."""
    bernoulli_p: float = 0.2
    """Probability of asking each step under the `bernoulli` rule."""
    advice_cap: int | None = None
    """Most advice one seed takes over the run (None: no limit); phrl-matched's cap (docs/deviations.md)."""
    target_rate: float = 0.07
    """`novelty`, `risk`, `hysteresis`: the share of steps whose score passes the online threshold (0.07: about
    QDP's own ask rate in the replication)."""
    stop_rate: float = 0.3
    """`hysteresis`: a seed asking goes on while its score stays in the top `stop_rate` of the window
    (>= target_rate)."""
    rule_window: int = 1000
    """`novelty`, `risk`, `hysteresis`: how many recent steps' scores set the threshold."""
    novelty_ensemble: int = 0
    """`novelty`, `hysteresis`: 0 scores a state by the twin critics' |Q1 - Q2|; K >= 2 by the action variance of K
    small policies per seed fitted to B_h by behaviour cloning (ThriftyDAgger's ensemble; needs advantage_loss,
    which keeps B_h). qdp.engine.advice.ensemble."""
    ensemble_hidden: int = 64
    """With `novelty_ensemble`: the members' width (two hidden layers); they learn at td3.actor_lr on td3.batch_size
    pairs per update."""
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
class LogConfig:
    """Writers beside the run's CSV logs (qdp.engine.loggers); they change nothing the run computes."""

    tensorboard: str | None = field(default=None, metadata=EXECUTION)
    """A folder for TensorBoard event files (DIR/<task>/<method>/seed<k>/: episodes.csv's and evals.csv's columns
    as scalars at the env step); None: none. Needs the tensorboard package."""
    wandb: str | None = field(default=None, metadata=EXECUTION)
    """A folder for offline W&B runs (DIR/wandb/offline-run-*/, one per seed: the same columns against
    `global_step`; `wandb sync` uploads them); None: none. Needs the wandb package."""
    wandb_project: str = field(default="qdp", metadata=EXECUTION)
    """The W&B project the offline runs belong to (where `wandb sync` puts them)."""


@dataclass(frozen=True)
class RunConfig:
    """One training run: a task, a method, seeds and budgets."""

    task: str = "pendulum"
    """Task card id (see `qdp tasks`)."""
    method: str = "td3"
    """Method id: a registered method, built in (the paper's four) or a plugin's (`qdp keys` lists them)."""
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
    log: LogConfig = field(default_factory=LogConfig)
    """Writers beside the CSV logs (TensorBoard)."""
    plugin: dict = field(default_factory=dict, hash=False)
    """The settings of the run's plugin rule and advisor: part name -> {setting: value}, every setting of theirs
    with the user's value or its default (keys `plugin.<part>.<setting>`, qdp.plugins); empty for built-in parts.
    Left out of `to_dict` when empty, so the records of runs without plugins read as before."""


_CHOICES = {
    "advice.human_pace": ("pause", "takeover"),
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
    for name, tp in field_types(cls).items():
        if dataclasses.is_dataclass(tp):
            out |= field_docs(tp, f"{prefix}{name}.")
    return out


def flat_keys(cls=RunConfig, prefix: str = "") -> dict[str, object]:
    """All settable dotted keys of a config class, mapped to their type."""
    out: dict[str, object] = {}
    for name, tp in field_types(cls).items():
        if cls is RunConfig and name == "plugin":  # its keys are the registered parts' (`plugin_keys`)
            continue
        if dataclasses.is_dataclass(tp):
            out.update(flat_keys(tp, f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = tp
    return out


def upgrade(config: dict) -> dict:
    """A recorded `to_dict` config (a run's config.json, a checkpoint's) with today's key names (`RENAMED`), as a
    new dict; a config already in today's names comes back equal."""
    out = {key: dict(value) if isinstance(value, dict) else value for key, value in config.items()}
    for old, new in RENAMED.items():
        section, name = old.split(".")
        part = out.get(section)
        if isinstance(part, dict) and name in part:
            part[new.split(".")[1]] = part.pop(name)
    return out


def _todays_names(keys: dict[str, object]) -> dict[str, object]:
    """`keys` (dotted key -> value) with each alias (`ALIASES`) under its key; an alias and its key both given is a
    ConfigError."""
    for alias, key in ALIASES.items():
        if alias in keys:
            if key in keys:
                raise ConfigError(f"'{alias}' is another name for '{key}', and both are given "
                                  f"({keys[alias]} and {keys[key]}); give one")
            keys[key] = keys.pop(alias)
    return keys


def make_config(overrides: dict[str, object] | None = None) -> RunConfig:
    """Resolve a RunConfig: defaults, then the method's delta, then the user's overrides.

    `overrides` maps dotted keys (``advice.queue_prefill``, a plugin's ``plugin.aim.delta``) to values, either typed
    or strings; an alias (`ALIASES`) stands for its key. Unknown keys, wrong types and invalid choices raise
    ConfigError naming the key; so does a plugin setting of a part the run does not use.
    """
    overrides = _todays_names(dict(overrides or {}))
    known = flat_keys()
    method = str(overrides.get("method", RunConfig.method))
    merged = {**_todays_names(dict(plugins.get("method", method).target)), **overrides}  # (a plugin's old names)
    own = {key: merged.pop(key) for key in list(merged) if key.startswith("plugin.")}
    for key in merged:
        if key not in known:
            close = [k for k in known if k.split(".")[-1] == key.split(".")[-1]]
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"unknown config key '{key}'{hint}; see `qdp keys`")
    typed = {key: coerce(key, value, known[key]) for key, value in merged.items()}
    if typed.get("advice.human_pace") == "realtime":
        raise ConfigError("advice.human_pace=realtime was redone as `takeover` (2026-12-17): the env runs live and "
                          "you hold SHIFT (or a stick) to take over; see docs/person.md")
    for key, choices in _CHOICES.items():
        if key in typed and typed[key] not in choices:
            raise ConfigError(f"config key '{key}' must be one of {', '.join(choices)}, got {typed[key]!r}")
    config = build(RunConfig, nest(typed))
    config = dataclasses.replace(config, plugin=_plugin_settings(config.advice, own))
    validate(config)
    return config


def _plugin_settings(advice: AdviceConfig, given: dict[str, object]) -> dict[str, dict[str, object]]:
    """The run's parts checked against the registry (advice.query_rule, advice.advisor) and the settings of those that
    declare any: each setting the user's value (`given`, keys `plugin.<part>.<setting>`) or its default."""
    rules, advisors = plugins.parts("rule"), plugins.parts("advisor")
    for key, value, known in (("advice.query_rule", advice.query_rule, ["never", *rules]),
                              ("advice.advisor", advice.advisor, list(advisors))):
        if value not in known:
            raise ConfigError(f"config key '{key}' must be one of {', '.join(known)}, got {value!r} (a plugin's part "
                              "is found through its package's entry point, or registered with qdp.plugins)")
    used = {} if advice.query_rule == "never" else {advice.query_rule: rules[advice.query_rule]}
    used.setdefault(advice.advisor, advisors[advice.advisor])
    for key in given:
        _, part, setting = (key.split(".", 2) + ["", ""])[:3]
        if part not in used:
            other = "; " + ", ".join(n for n, p in used.items() if p.settings) if any(p.settings for p in
                                                                                      used.values()) else ""
            raise ConfigError(f"config key '{key}': this run uses no part '{part}' (advice.query_rule="
                              f"{advice.query_rule}, advice.advisor={advice.advisor}){other}; see `qdp keys`")
        if setting not in used[part].settings:
            raise ConfigError(f"unknown config key '{key}'; {part}'s settings: "
                              f"{', '.join(used[part].settings) or 'none'} (see `qdp keys`)")
    out = {}
    for name, part in used.items():
        if part.settings:
            mine = {key.split(".", 2)[2]: value for key, value in given.items() if key.split(".")[1] == name}
            out[name] = plugins.plugin_settings(part, mine)
    return out


def to_dict(config: RunConfig) -> dict:
    """A JSON-ready nested dict of the config (no `plugin` entry when the run uses no plugin settings)."""
    out = dataclasses.asdict(config)
    if not out["plugin"]:
        del out["plugin"]
    return out


def methods() -> dict[str, dict[str, object]]:
    """Each registered method's config delta, by name (qdp.plugins)."""
    return plugins.methods()


def config_hash(config: dict) -> str:
    """SHA-256 of a `to_dict` config as canonical JSON (sorted keys): equal configs, equal hashes."""
    import hashlib
    import json

    return hashlib.sha256(json.dumps(config, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
