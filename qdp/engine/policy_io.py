"""Policy files (experts, final actors): save one seed's actor, load it back with checks."""

from __future__ import annotations

import io
from pathlib import Path

import torch

from qdp import files
from qdp.engine.networks import Actor
from qdp.errors import ConfigError
from qdp.files import file_sha256

FORMAT = "qdp-policy/1"


def atomic_torch_save(obj, path: Path) -> None:
    """torch.save written whole or not at all (qdp.files).

    The archive is built in memory: torch.save to a path names the zip's entries after that path (here a
    random temporary name), so equal objects would give files with different bytes and SHA-256s.
    """
    data = io.BytesIO()
    torch.save(obj, data)
    files.write_bytes(path, data.getvalue())


def actor_state(actor: Actor, seed_index: int) -> dict[str, torch.Tensor]:
    """One seed's actor parameters, unbatched copies."""
    return {name: p.detach()[seed_index].clone().cpu() for name, p in actor.named_parameters()}


def save_policy(path: Path, actor_params: dict[str, torch.Tensor], task: str, obs_dim: int, act_dim: int,
                hidden: int, meta: dict | None = None) -> None:
    """Write a policy file holding one actor (parameters as returned by `actor_state`)."""
    atomic_torch_save({"format": FORMAT, "task": task, "obs_dim": obs_dim, "act_dim": act_dim,
                       "hidden": hidden, "params": actor_params, "meta": meta or {}}, path)


def save_actors(actor: Actor, paths: list[Path], task: str, obs_dim: int, act_dim: int, hidden: int,
                metas: list[dict]) -> None:
    """One policy file per group of a seed-batched actor: group k to paths[k], with metas[k]."""
    for k, (path, meta) in enumerate(zip(paths, metas)):
        save_policy(path, actor_state(actor, k), task, obs_dim, act_dim, hidden, meta=meta)


def check_record_hash(path: Path) -> None:
    """If an expert.json beside `path` records this file, its SHA-256 must match (else ConfigError)."""
    record_path = path.parent / "expert.json"
    if not record_path.is_file():
        return
    import json

    try:
        record = json.loads(record_path.read_text())
    except json.JSONDecodeError as err:
        raise ConfigError(f"expert record {record_path} is not valid JSON: {err}") from None
    for entry in record.values():
        if isinstance(entry, dict) and entry.get("file") == path.name:
            if entry.get("sha256") != file_sha256(path):
                raise ConfigError(f"policy file {path} does not match the SHA-256 in {record_path} "
                                  "(changed or damaged since its record was written)")


def load_policy(path: Path, task: str, obs_dim: int, act_dim: int, how_to_make: str = "") -> Actor:
    """A one-group Actor from a policy file; a missing, corrupt, changed or mismatched file is a ConfigError."""
    path = Path(path)
    hint = f" ({how_to_make})" if how_to_make else ""
    if path.is_dir():
        raise ConfigError(f"policy file {path} is a folder; give the .pt file in it (e.g. {path / 'expert.pt'})")
    if not path.is_file():
        raise ConfigError(f"policy file {path} does not exist{hint}")
    check_record_hash(path)
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many types for a damaged file
        raise ConfigError(f"policy file {path} is corrupt or not a policy ({type(err).__name__}){hint}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ConfigError(f"policy file {path} is not a {FORMAT} file{hint}")
    lacking = [k for k in ("task", "obs_dim", "act_dim", "hidden", "params") if k not in data]
    if lacking:
        raise ConfigError(f"policy file {path} lacks {', '.join(lacking)}: damaged or written by hand{hint}")
    if (data["obs_dim"], data["act_dim"]) != (obs_dim, act_dim):
        raise ConfigError(
            f"policy file {path} was made for obs/action sizes {data['obs_dim']}/{data['act_dim']} "
            f"(task '{data['task']}'), but task '{task}' has {obs_dim}/{act_dim}")
    actor = Actor(obs_dim, act_dim, data["hidden"], [torch.Generator()])
    try:
        actor.load_state_dict({k: v.unsqueeze(0) for k, v in data["params"].items()})
    except (RuntimeError, KeyError) as err:
        raise ConfigError(f"policy file {path} has unexpected parameters: {str(err).splitlines()[0]}") from None
    actor.requires_grad_(False)
    return actor
