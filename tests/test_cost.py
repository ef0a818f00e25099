"""`qdp cost` on hand-made run folders: every seed group, finished or still training, and a table that agrees with
itself before the first episode ends (issues 32, 33)."""

import json

import pandas as pd
import pytest

from qdp.engine.runlog import EPISODE_COLUMNS
from qdp.errors import ConfigError
from qdp.runfiles import ADVICE_LOG
from qdp.study.cost import run_cost


def _record(folder, seeds, advisor="expert"):
    folder.mkdir(parents=True, exist_ok=True)
    config = {"task": "pendulum", "seeds": list(seeds), "advice": {"advisor": advisor, "gate": "qdp",
                                                                   "return_gate": None}}
    (folder / "config.json").write_text(json.dumps({"config": config}))


def _episodes(folder, rows):
    table = pd.DataFrame([{c: 0 for c in EPISODE_COLUMNS} | row for row in rows], columns=EPISODE_COLUMNS)
    table.to_csv(folder / "episodes.csv", index=False)


def _log(folder, steps, answered):
    pd.DataFrame({"step": steps, "answered": answered, "how": ["answer" if a else "timeout" for a in answered],
                  "latency_s": [1.0] * len(steps)}).to_csv(folder / ADVICE_LOG, index=False)


def test_every_seed_group_finished_or_in_progress_is_listed(tmp_path):
    out = tmp_path / "run"
    _record(out / "seed0", (0,))  # a published group
    _episodes(out / "seed0", [{"episode": 1, "step": 200, "queries": 5, "advice": 3, "r_episode": -900.0}])
    _record(out / ".partial-s1-2", (1, 2), advisor="human")  # a group still training: seed 1 has a finished
    (out / ".partial-s1-2" / "seed1").mkdir()               # episode, seed 2 none yet
    _episodes(out / ".partial-s1-2" / "seed1", [{"episode": 1, "step": 200, "queries": 2, "advice": 2}])
    _log(out / ".partial-s1-2" / "seed1", [10, 20, 250], [True, True, False])
    (out / ".partial-s1-2" / "seed2").mkdir()
    _log(out / ".partial-s1-2" / "seed2", [5, 9], [True, False])
    table = run_cost(out).set_index("seed")
    assert list(table.index) == [0, 1, 2] and list(table["state"]) == ["finished", "in progress", "in progress"]
    assert table.loc[0, "prompts"] == 5 and table.loc[0, "advised"] == 3 and pd.isna(table.loc[0, "answered"])
    # with a log the prompts are the log's, the unfinished episode's included
    assert (table.loc[1, "prompts"], table.loc[1, "prompts_unfinished"], table.loc[1, "answered"]) == (3, 1, 2)
    assert (table.loc[2, "episodes"], table.loc[2, "prompts"], table.loc[2, "answered"], table.loc[2, "timeouts"],
            table.loc[2, "advised"]) == (0, 2, 1, 1, 0)


def test_a_malformed_record_or_a_missing_log_is_named(tmp_path):
    out = tmp_path / "run"
    (out / "seed0").mkdir(parents=True)
    (out / "seed0" / "config.json").write_text("{not json")
    with pytest.raises(ConfigError, match="seed0/config.json is not a run record"):
        run_cost(out)
    _record(out / "seed0", (0,))
    with pytest.raises(ConfigError, match="seed0/episodes.csv is missing"):
        run_cost(out)
    with pytest.raises(ConfigError, match="holds no run, finished or in progress"):
        run_cost(tmp_path / "empty")


def test_a_seed_the_run_names_without_its_folder_is_said_and_a_malformed_run_record_is_an_error(tmp_path, capsys):
    out = tmp_path / "run"
    _record(out, (0, 1))  # the run's own config.json names seeds 0 and 1; seed1/ was deleted
    _record(out / "seed0", (0, 1))
    _episodes(out / "seed0", [{"episode": 1, "step": 200, "queries": 5, "advice": 3}])
    assert list(run_cost(out)["seed"]) == [0]
    assert "names seed(s) 1, which have no seed folder" in capsys.readouterr().err
    (out / "config.json").write_text("{not json")
    with pytest.raises(ConfigError, match=r"run/config.json is not a run record"):
        run_cost(out)
