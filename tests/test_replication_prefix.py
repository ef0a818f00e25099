"""The shipped replication runs are reproducible: a prefix of a shipped cell, re-run from this code, equals the
shipped log bit for bit (issue 15). Slow: a few minutes of a 5-seed run per cell.

Bit for bit holds on the kind of CPU that ran the cell, which the test checks first and otherwise skips, saying
so: the Pendulum cells ran the bfloat16 fast path on a CPU with AMX (elsewhere the engine falls back to float32, or
runs AVX512-BF16 kernels, and either rounds differently); the LunarLander cells (phase two, `c055989`) ran the
compiled float32 path, QDP-HRL's all on an AVX2-only CPU (float32 kernels for AVX-512 round differently)."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from conftest import TINY
from qdp.config import make_config
from qdp.engine.train import Trainer
from qdp.engine.update import native_bf16
from qdp.files import file_sha256
from qdp.tasks import get_card

ROOT = Path(__file__).resolve().parent.parent
PREFIX = {  # env steps of each cell re-run, with advice and updates in them
    "pendulum": 10_000,     # 50 episodes; Pendulum's advice stops around episode 35
    "lunarlander": 5_000,   # ~20 episodes per seed: advice throughout, 3000 updates
}


def flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in d.items():
        out |= flat(value, f"{prefix}{key}.") if isinstance(value, dict) else {f"{prefix}{key}": value}
    return out


def cpu_flags() -> set[str]:
    """The CPU's feature flags (Linux /proc/cpuinfo; empty where it cannot be read)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    return {flag for line in text.splitlines() if line.startswith("flags") for flag in line.split(":", 1)[1].split()}


def cpu_mismatch(task: str, record: dict) -> str | None:
    """Why this CPU cannot reproduce the task's shipped cells bit for bit, or None."""
    if record["config"]["td3"]["hidden_dtype"] == "bfloat16" and not native_bf16("cpu"):
        return (f"the shipped {task} cells ran bfloat16 on a CPU with native bf16; this CPU has none, so its "
                "float32 fallback rounds differently (the check needs the study's kind of CPU)")
    if record["config"]["td3"]["hidden_dtype"] == "bfloat16" and "amx_bf16" not in cpu_flags():
        # measured 2026-12-21 on an AVX512-BF16 CPU without AMX: the first episode's return agreed to 3e-4, the
        # later ones not at all (oneDNN's bf16 kernels there are not AMX's)
        return (f"the shipped {task} cells ran bfloat16 on an AMX CPU; this one has native bf16 without AMX, "
                "whose bf16 kernels round differently")
    if task == "lunarlander" and torch.backends.cpu.get_cpu_capability() != "AVX2":
        return (f"the shipped {task} cells ran float32 on an AVX2 CPU; this one is "
                f"{torch.backends.cpu.get_cpu_capability()}, whose kernels round differently")
    return None


@pytest.mark.slow
@pytest.mark.parametrize("task", sorted(PREFIX))
def test_a_prefix_of_a_shipped_cell_is_reproduced_bit_for_bit(tmp_path, task):
    cell = ROOT / "results" / "replication" / task / "qdp-hrl"
    record_path = cell / "seed0" / "config.json"
    if not record_path.is_file():
        pytest.skip(f"the replication's {task} runs are not committed yet (issue 15)")
    record = json.loads(record_path.read_text())
    reason = cpu_mismatch(task, record)
    if reason:
        pytest.skip(reason)
    expert = ROOT / "experts" / task / Path(record["expert"]).name  # recorded as the worktree's path
    assert file_sha256(expert) == record["expert_sha256"], "the shipped expert changed since the study ran"
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in flat(record["config"]).items()}
    config = make_config(values)
    trainer = Trainer(config, get_card(task), tmp_path / "prefix", expert=expert)

    def stop(t, k, row):
        if t.step >= PREFIX[task]:
            t.finish_early = True

    trainer.on_episode = stop
    trainer.run()
    trainer.close()
    for seed in config.seeds:
        shipped = pd.read_csv(cell / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        ours = pd.read_csv(tmp_path / "prefix" / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        assert len(ours) >= 3 and ours["step"].iloc[-1] <= PREFIX[task] + get_card(task).max_episode_steps
        assert ours["advice"].sum() > 0
        ours = ours[shipped.columns]  # columns added since the cell ran (runlog.ADDED_COLUMNS) are not compared
        pd.testing.assert_frame_equal(ours, shipped.iloc[:len(ours)], check_exact=True)
        shipped_evals = pd.read_csv(cell / f"seed{seed}" / "evals.csv").drop(columns="wall_time")
        ours_evals = pd.read_csv(tmp_path / "prefix" / f"seed{seed}" / "evals.csv").drop(columns="wall_time")
        periodic = shipped_evals[shipped_evals["step"] <= ours["step"].iloc[-1]].reset_index(drop=True)
        pd.testing.assert_frame_equal(ours_evals.iloc[:len(periodic)], periodic, check_exact=True)


def test_periodic_evaluations_reset_on_the_shipped_runs_episode_seeds(tmp_path):
    """Each run seed evaluates on its own consecutive reset seeds below 2**31, the same at every evaluation: the
    values every shipped evals.csv was made with (another derivation would not reproduce them). Fast; in this file
    rather than test_engine.py so that mutmut's saved pass keeps test_engine's verdicts (docs/testing.md)."""
    from qdp.engine.evaluate import periodic_eval_seeds

    seeds = periodic_eval_seeds((0, 3), 3)
    assert seeds.dtype == np.int64
    assert seeds.tolist() == [[1195938075, 1195938076, 1195938077], [1927759930, 1927759931, 1927759932]]
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 0), "total_steps": 200, **TINY,
                          "eval_episodes": 2})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    trainer.close()
    assert trainer.eval_reset.tolist() == [[1927759930, 1927759931], [1195938075, 1195938076]]
