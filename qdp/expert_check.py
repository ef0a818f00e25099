"""Is a pretrained advisor fit to advise: the checks on an expert.json record that `qdp pretrain` warns about, and
that `qdp train` and the Snakemake DAG refuse to advise with unless `advice.expert_check` is false.

- the expert must be clearly above the random policy: its evaluated mean beats the random policy's (on the same
  reset seeds, in the record's `random`) by more than 3 standard errors of the difference and by at least
  `WEAK_SHARE` of the way from random to the card's expert target;
- the sub-optimal expert must not be the expert itself (byte-identical files: QDP-subHRL would be QDP-HRL).

A record written before the random policy was evaluated beside the experts has no `random`: only the second check
applies to it. No torch here: the DAG imports this module while it plans.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

WEAK_SHARE = 0.25
"""The least share of the way from the random policy's return to the card's expert target that an expert covers."""
OVERRIDE = "advice.expert_check=false"


def problems(record: dict, expert_target: float) -> dict[str, list[str]]:
    """What is wrong with the experts of `record` (an expert.json), by file role: {"expert": [...], "subexpert":
    [...]} (empty lists: fit)."""
    out: dict[str, list[str]] = {"expert": [], "subexpert": []}
    expert, sub, random = record.get("expert") or {}, record.get("subexpert") or {}, record.get("random")
    if random and "eval_mean" in expert:
        gain = expert["eval_mean"] - random["eval_mean"]
        se = math.hypot(expert.get("eval_std", 0.0) / math.sqrt(max(len(expert.get("eval_returns", [])), 1)),
                        random.get("eval_std", 0.0) / math.sqrt(max(random.get("episodes", 1), 1)))
        need = max(3.0 * se, WEAK_SHARE * (expert_target - random["eval_mean"]))
        if gain <= need:
            reached = "reached" if expert.get("target_reached") else "did not reach"
            out["expert"].append(
                f"the expert scores {expert['eval_mean']:.1f} against the random policy's {random['eval_mean']:.1f} "
                f"(it {reached} its target {expert_target:g}; it must beat random by more than {need:.1f}: 3 "
                f"standard errors and {WEAK_SHARE:g} of the way to the target)")
    if expert.get("sha256") and expert.get("sha256") == sub.get("sha256"):
        out["subexpert"].append("subexpert.pt is the same file as expert.pt (pretraining reached neither rung "
                                "apart): QDP-subHRL would be QDP-HRL")
    return out


def check_file(path: Path, role: str, expert_target: float) -> list[str]:
    """The problems of the policy file `path` acting as `role` ("expert" or "subexpert"), from the expert.json beside
    it, if that record describes this very file (same name and SHA-256); [] when there is no such record."""
    from qdp.files import file_sha256

    record_path = Path(path).with_name("expert.json")
    if not Path(path).is_file():  # (a file still to be made: the DAG plans it, `qdp train` says it is missing)
        return []
    try:
        record = json.loads(record_path.read_text())
    except (OSError, ValueError):
        return []
    entry = record.get(role) or {}
    if entry.get("file") != Path(path).name or entry.get("sha256") != file_sha256(path):
        return []
    return problems(record, expert_target)[role]


def refusal(found: list[str], where: str, how: str = f"--set {OVERRIDE}") -> str:
    """The one-line message that refuses to advise with a flagged expert."""
    return f"{where}: {'; '.join(found)}. Retrain it (a longer `qdp pretrain`), or pass {how} to advise with it anyway"
