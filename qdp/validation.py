"""Range checks of a run config that its types alone do not catch; each failure is a ConfigError naming the key."""

from __future__ import annotations

import typing

from qdp.errors import ConfigError

if typing.TYPE_CHECKING:
    from qdp.config import RunConfig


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
