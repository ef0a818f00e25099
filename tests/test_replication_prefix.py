"""The shipped replication runs are reproducible: a prefix of one shipped cell, re-run from this code, equals
the shipped log bit for bit (issue 15). Slow: ~4 min of a compiled 5-seed run.

Bit for bit holds on the kind of CPU that ran the cell: the Pendulum cells ran the bfloat16 fast path on a CPU
with native bf16 (AMX); elsewhere (e.g. an AVX2-only CPU, where bf16 would be emulated and the engine falls back
to float32) the rounding differs and the test is skipped, saying so."""

import json
from pathlib import Path

import pandas as pd
import pytest

from qdp.config import make_config
from qdp.engine.policy_io import file_sha256
from qdp.engine.train import Trainer
from qdp.engine.update import native_bf16
from qdp.tasks import get_card

ROOT = Path(__file__).resolve().parent.parent
CELL = ROOT / "results" / "replication" / "pendulum" / "qdp-hrl"
PREFIX = 10_000  # env steps: 50 Pendulum episodes, advice included (it stops around episode 35)


def flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in d.items():
        out |= flat(value, f"{prefix}{key}.") if isinstance(value, dict) else {f"{prefix}{key}": value}
    return out


@pytest.mark.slow
def test_a_prefix_of_a_shipped_cell_is_reproduced_bit_for_bit(tmp_path):
    record_path = CELL / "seed0" / "config.json"
    if not record_path.is_file():
        pytest.skip("the replication's Pendulum runs are not committed yet (issue 15)")
    record = json.loads(record_path.read_text())
    if record["config"]["td3"]["hidden_dtype"] == "bfloat16" and not native_bf16("cpu"):
        pytest.skip("the shipped Pendulum cells ran bfloat16 on a CPU with native bf16; this CPU has none, so its "
                    "float32 fallback rounds differently (the check needs the study's kind of CPU)")
    expert = ROOT / "experts" / "pendulum" / Path(record["expert"]).name  # recorded as the worktree's path
    assert file_sha256(expert) == record["expert_sha256"], "the shipped expert changed since the study ran"
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in flat(record["config"]).items()}
    config = make_config(values)
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "prefix", expert=expert)

    def stop(t, k, row):
        if t.step >= PREFIX:
            t.finish_early = True

    trainer.on_episode = stop
    trainer.run()
    trainer.close()
    for seed in config.seeds:
        shipped = pd.read_csv(CELL / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        ours = pd.read_csv(tmp_path / "prefix" / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        assert ours["step"].iloc[-1] == PREFIX
        pd.testing.assert_frame_equal(ours, shipped.iloc[:len(ours)], check_exact=True)
        shipped_evals = pd.read_csv(CELL / f"seed{seed}" / "evals.csv").drop(columns="wall_time")
        ours_evals = pd.read_csv(tmp_path / "prefix" / f"seed{seed}" / "evals.csv").drop(columns="wall_time")
        periodic = shipped_evals[shipped_evals["step"] <= PREFIX].reset_index(drop=True)
        pd.testing.assert_frame_equal(ours_evals.iloc[:len(periodic)], periodic, check_exact=True)
