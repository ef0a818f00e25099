"""What a run or a report records about where its numbers came from: package versions, the git revision, and a
run's config.json record (config, fallbacks, task card, versions, CPU, revision, advisor file)."""

from __future__ import annotations

import os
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


# What a training run writes but never reads: changes there do not make its code a modified tree (the trainers
# rewrite tracked method-level config.json files under results/; scripts/run_replication.sh ignores results/ too).
RUN_OUTPUTS = ("results", "logs", "reports")


def git_changes(ignore: tuple[str, ...] = (), untracked: bool = False) -> list[str] | None:
    """Tracked paths modified outside the `ignore` folders, and with `untracked` the files git neither tracks nor
    ignores there (a report's inputs that no commit holds, e.g. cells copied into a shipped study's folder); None
    where git cannot say."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                              f"--untracked-files={'all' if untracked else 'no'}", "--", ".",
                              *(f":(exclude){path}" for path in ignore)],
                             capture_output=True, text=True, timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return [line[3:] for line in out.splitlines() if line.strip()]


def git_revision(ignore: tuple[str, ...] = (), changes: list[str] | None = None) -> str:
    """The project's git revision (with '-dirty' when the tree has changes outside the `ignore` paths: `changes`,
    that `git_changes(ignore)` where not given), or 'unknown'."""
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return rev + ("-dirty" if (git_changes(ignore) if changes is None else changes) else "")


def cpu_model() -> str:
    """The CPU's model name as /proc/cpuinfo gives it (e.g. 'AMD EPYC'), else platform's, else 'unknown'."""
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_label(versions: dict) -> str:
    """A run record's `versions` as one CPU label: 'AMD EPYC (AVX512)', or the capability alone where the record
    predates the model (cells trained before 2026-12-24), or 'not recorded'."""
    capability = str(versions.get("cpu_capability", "not recorded"))
    return f"{versions['cpu_model']} ({capability})" if versions.get("cpu_model") else capability


def cpu_description() -> str:
    """This machine's CPU label (`cpu_label`): what a measurement or a cell runs on."""
    import torch

    return cpu_label({"cpu_model": cpu_model(), "cpu_capability": torch.backends.cpu.get_cpu_capability()})


def run_record(config: dict, card, expert: Path | None, effective: dict) -> dict:
    """What a run's config.json records besides the logs: config, what it effectively ran with (fallbacks), the
    task card, versions and CPU, revision (and the modified code paths where it is '-dirty'), advisor file."""
    import torch

    versions = package_versions() | {"cpu_capability": torch.backends.cpu.get_cpu_capability(),
                                     "cpu_model": cpu_model(), "cpu_count": os.cpu_count()}
    changes = git_changes(RUN_OUTPUTS) or []
    return {"config": config, "effective": effective, "task_card": card.__dict__, "versions": versions,
            "git": git_revision(RUN_OUTPUTS, changes),
            "git_changes": changes[:20] + (["…"] if len(changes) > 20 else []),
            "expert": str(expert) if expert else None,
            "expert_sha256": file_sha256(expert) if expert else None}
