"""The shipped replication runs are reproducible: a prefix of one shipped cell, re-run from this code, equals
the shipped log bit for bit (issue 15). Slow: ~4 min of a compiled 5-seed run."""

import json
from pathlib import Path

import pandas as pd
import pytest

from qdp.config import make_config
from qdp.policy_io import file_sha256
from qdp.tasks import get_card
from qdp.train import Trainer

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
