"""Range checks of a run config that its types alone do not catch; each failure is a ConfigError naming the key."""

from __future__ import annotations

import math
import os
import typing

from qdp.errors import ConfigError
from qdp.overrides import flat_values

if typing.TYPE_CHECKING:
    from qdp.config import RunConfig


def validate(config: RunConfig) -> None:
    """Range checks that types alone do not catch."""
    _check_finite(config)
    td3 = config.td3
    checks = [
        ("total_steps", config.total_steps > 0, "must be > 0"),
        ("seeds", len(config.seeds) > 0, "needs at least one seed"),
        ("seeds", all(s >= 0 for s in config.seeds), "must be >= 0 (the study's schema forbids negative seeds too)"),
        ("threads", config.threads <= MAX_THREADS, f"must be <= {MAX_THREADS}"),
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
        ("advice.novelty_ensemble", config.advice.novelty_ensemble == 0 or 2 <= config.advice.novelty_ensemble <= 64,
         "must be 0 (the twin critics) or 2 to 64 members (one member has nothing to disagree with)"),
        ("advice.novelty_ensemble", config.advice.novelty_ensemble == 0
         or config.advice.query_rule in ("novelty", "hysteresis"),
         f"scores states for the novelty and hysteresis rules only; advice.query_rule is {config.advice.query_rule}"),
        ("advice.novelty_ensemble", config.advice.novelty_ensemble == 0 or config.advice.advantage_loss,
         "fits its members to B_h, which only a run with advice.advantage_loss=true keeps"),
        ("advice.ensemble_hidden", config.advice.ensemble_hidden > 0, "must be > 0"),
        ("advice.advisor_epsilon", 0.0 <= config.advice.advisor_epsilon <= 1.0, "must be in [0, 1]"),
        ("advice.advisor_abstain", 0.0 <= config.advice.advisor_abstain <= 1.0, "must be in [0, 1]"),
        ("advice.return_ema", 0.0 <= config.advice.return_ema < 1.0, "must be in [0, 1)"),
    ]
    clamp = config.advice.advantage_clamp
    budget = config.advice.advice_cap
    checks.append(("advice.advice_cap", budget is None or budget >= 0, "must be >= 0 or none"))
    checks.append(("advice.advantage_clamp", clamp is None or clamp > 0, "must be > 0 or none"))
    advice = config.advice
    checks += [
        ("advice.advisor_delay", advice.advisor_delay >= 0, "must be >= 0"),
        ("advice.human_timeout", advice.human_timeout > 0, "must be > 0 (seconds)"),
        ("advice.human_fps", advice.human_fps >= 0, "must be >= 0 (0: the env's render rate)"),
        ("advice.human_per_minute", advice.human_per_minute >= 0, "must be >= 0 (0: no cap)"),
        ("advice.human_min_gap", advice.human_min_gap >= 0, "must be >= 0 env steps (0: none)"),
        ("advice.human_break", advice.human_break >= 0, "must be >= 0 seconds"),
        ("advice.human_scale", 1 <= advice.human_scale <= 4, "must be 1, 2, 3 or 4"),
        ("advice.advisor", advice.advisor not in ("human", "replay") or len(config.seeds) == 1,
         f"= {advice.advisor} advises one seed; got seeds {config.seeds} (give one seed)"),
        ("advice.advice_log", advice.advisor not in ("replay", "clone") or advice.advice_log is not None,
         f"is needed with advice.advisor={advice.advisor}: the advice_log.csv a human run wrote"),
    ]
    checks.append(("td3.batch_size", td3.batch_size <= td3.buffer_size,
                   f"({td3.batch_size}) must be <= td3.buffer_size ({td3.buffer_size})"))
    for key, ok, message in checks:
        if not ok:
            raise ConfigError(f"config key '{key}' {message}")
    if config.device != "cpu":
        check_device(config.device)


MAX_THREADS = 1024
"""More torch threads than any machine this runs on has cores."""

FINITE_EXCEPT = {"advice.return_gate": "inf: the gate never closes"}
"""Keys that may be +inf (and what it means); every other number must be finite, and none may be NaN."""


def _check_finite(config) -> None:
    """No NaN anywhere, no infinity but where FINITE_EXCEPT allows it (a NaN threshold compares false forever; an
    infinite gap or learning start silently disables what it gates)."""
    for key, value in flat_values(config).items():
        if isinstance(value, float) and not math.isfinite(value):
            if not (math.isinf(value) and value > 0 and key in FINITE_EXCEPT):
                raise ConfigError(f"config key '{key}' must be a finite number, got {value}")


def check_run(config, obs_dim: int, act_dim: int, episode_steps: int, memory_bytes: int | None = None) -> None:
    """The checks that need the task: a buffer that holds an episode (a resume replays the current episode from B),
    an advisor delay shorter than an episode, and the memory the run's tensors take against the machine's."""
    td3, advice = config.td3, config.advice
    if td3.buffer_size < min(episode_steps, config.total_steps):
        raise ConfigError(f"config key 'td3.buffer_size' ({td3.buffer_size}) must hold at least one episode "
                          f"({episode_steps} steps on this task): a resumed run replays its current episode from B")
    if advice.advisor_delay >= episode_steps:
        raise ConfigError(f"config key 'advice.advisor_delay' ({advice.advisor_delay}) must be shorter than an "
                          f"episode ({episode_steps} steps on this task)")
    parts = memory_parts(config, obs_dim, act_dim)
    total = sum(parts.values())
    memory_bytes = memory_bytes if memory_bytes is not None else _device_memory(config.device)
    if memory_bytes and total > memory_bytes:
        key = max(parts, key=parts.get)
        raise ConfigError(f"this run needs about {total / 2**30:.1f} GiB for its tensors, more than its device's "
                          f"{memory_bytes / 2**30:.1f} GiB; most of it ({parts[key] / 2**30:.1f} GiB) comes from "
                          f"'{key}': lower it")


def memory_parts(config, obs_dim: int, act_dim: int) -> dict[str, float]:
    """Bytes of the run's big tensors (float32) by the key that sizes them: B and B_h (`td3.buffer_size`, capped at
    total_steps), the networks with targets, Adam moments and gradients (`td3.hidden`), Que (`advice.queue_len`),
    the delay ring (`advice.advisor_delay`)."""
    E, td3, advice = len(config.seeds), config.td3, config.advice
    capacity = min(td3.buffer_size, config.total_steps)
    per_step = (2 * obs_dim + act_dim + 2) + ((obs_dim + act_dim + 1) if advice.advantage_loss else 0)
    h = td3.hidden
    actor = obs_dim * h + h * h + h * act_dim + 2 * h + act_dim
    critic = 2 * ((obs_dim + act_dim) * h + h * h + h + 2 * h + 1)
    return {"td3.buffer_size": 4.0 * E * capacity * per_step,
            "td3.hidden": 4.0 * E * (actor + critic) * 5,  # parameters, targets, two Adam moments, gradients
            "advice.queue_len": 4.0 * E * advice.queue_len,
            "advice.advisor_delay": 4.0 * E * advice.advisor_delay * (obs_dim + 2 * act_dim)}


def _device_memory(device: str) -> int | None:
    """Bytes of memory where the run's tensors live: the GPU's on a CUDA device, else the machine's RAM."""
    if device.startswith("cuda"):
        import torch

        return int(torch.cuda.get_device_properties(torch.device(device)).total_memory)
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def check_device(name: str) -> None:
    """A device torch knows and this machine has (torch is imported only for a device other than cpu)."""
    import torch

    try:
        device = torch.device(name)
    except RuntimeError:
        raise ConfigError(f"device '{name}' is not a torch device (e.g. cpu, cuda, cuda:1)") from None
    if device.type not in ("cpu", "cuda", "mps", "xpu"):
        raise ConfigError(f"device '{name}' holds no data a run can compute on (use cpu or cuda)")
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ConfigError(f"device '{name}': this machine has no CUDA device (torch {torch.__version__})")
    if device.type == "cuda" and device.index is not None and device.index >= torch.cuda.device_count():
        raise ConfigError(f"device '{name}': this machine has {torch.cuda.device_count()} CUDA device(s)")
