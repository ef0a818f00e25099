"""What a run or a report records about where its numbers came from: package versions, the git revision, and a
run's config.json record (config, fallbacks, task card, versions, CPU, revision, advisor file)."""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata
from pathlib import Path

from qdp.files import ROOT, file_sha256


def package_versions() -> dict[str, str]:
    """Versions of the packages a run's numbers depend on."""
    out = {"python": platform.python_version()}
    for name in ("torch", "gymnasium", "numpy", "box2d", "mujoco"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def git_revision(ignore: tuple[str, ...] = ()) -> str:
    """The project's git revision (with '-dirty' when the tree has changes outside the `ignore` paths), or
    'unknown'."""
    root = ROOT
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--", ".",
                                *(f":(exclude){path}" for path in ignore)],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def run_record(config: dict, card, expert: Path | None, effective: dict) -> dict:
    """What a run's config.json records besides the logs: config, what it effectively ran with (fallbacks), the
    task card, versions and CPU, revision, advisor file."""
    import torch

    versions = package_versions() | {"cpu_capability": torch.backends.cpu.get_cpu_capability()}
    return {"config": config, "effective": effective, "task_card": card.__dict__, "versions": versions,
            "git": git_revision(), "expert": str(expert) if expert else None,
            "expert_sha256": file_sha256(expert) if expert else None}
