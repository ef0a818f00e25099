"""`qdp bench`'s arithmetic and its engine worker (the SB3 rows need the `bench` extra, not tested here)."""

import pytest

from qdp.bench.command import bracket, schedule
from qdp.bench.roofline import roofline, update_flops
from qdp.bench.workers import engine_worker, run_worker


def test_update_flops_by_hand():
    # obs 1, act 1, hidden 2, batch 1: actor 2*(1*2 + 2*2 + 2*1) = 16, critic 2*(2*2 + 2*2 + 2*1) = 20
    # critic step 16 + 2*20 + 2*20*3 = 176; actor step 16*3 + 20*2 = 88, every 2nd update
    assert update_flops(1, 1, 2, 1, 2) == 176 + 88 / 2
    # only the hidden x hidden products (2*2*2 = 8 a pass): actor 8, critic 8; critic step 8 + 16 + 48 = 72,
    # actor step 24 + 16 = 40
    assert update_flops(1, 1, 2, 1, 2, part="hidden") == 72 + 40 / 2
    # QDP-HRL's advantage on Q1 (eq. 9): actor forward 16 + Q1 forward and backward over 2 x batch rows 2*20*3
    assert update_flops(1, 1, 2, 1, 2, advantage="q1") == 176 + 16 + 120 + 88 / 2
    assert update_flops(1, 1, 2, 1, 2, advantage="both") == 176 + 16 + 240 + 88 / 2


def test_roofline_of_each_precision_by_hand():
    # 10 GFLOP an update, 4 of them hidden products; 100 GFLOP/s float32, 400 in bfloat16
    assert roofline(10e9, 4e9, 100.0, 400.0, "float32") == pytest.approx(10.0)
    assert roofline(10e9, 4e9, 100.0, 400.0, "bfloat16") == pytest.approx(1 / (6 / 100 + 4 / 400))


def test_engine_worker_times_windows_of_steps_that_each_update():
    out = engine_worker("pendulum", seeds=2, warm=3, measure=4, repeats=2, threads=1, device="cpu",
                         method="td3", dtype="float32", compile=False)
    # warm-up plus two windows of 4 steps, one update per step from the first step on
    assert out["steps"] == 3 + 2 * 4 and out["updates"] == out["steps"]
    assert len(out["steps_per_s"]) == 2 and all(0 < r < float("inf") for r in out["updates_per_s_per_seed"])


def test_an_engine_row_runs_at_the_threads_the_bench_prints():
    # the worker's own process, as `qdp bench` runs it: torch's thread count read after the timed windows
    spec = {"kind": "engine", "task": "pendulum", "seeds": 1, "warm": 2, "measure": 3, "repeats": 1, "threads": 2,
            "device": "cpu", "method": "td3", "dtype": "float32", "compile": False}
    assert run_worker(spec)["threads"] == 2
    assert run_worker(spec | {"threads": 1})["threads"] == 1


def test_a_measurement_on_other_threads_than_reported_is_refused(monkeypatch):
    import subprocess

    import qdp.bench.workers as workers

    def one_thread(argv, **kwargs):  # a worker whose Trainer reset torch to one thread
        return subprocess.CompletedProcess(argv, 0, '{"steps_per_s": [1.0], "threads": 1}\n', "")

    monkeypatch.setattr(workers.subprocess, "run", one_thread)
    with pytest.raises(RuntimeError, match="ran on 1 threads, not the 2"):
        workers.run_worker({"kind": "engine", "threads": 2})


def test_each_engine_row_is_bracketed_by_the_sb3_runs_around_it():
    # SB3 runs 0 | rows 0 1 2 | SB3 1 | rows 3 4 5 | SB3 2 | row 6 | SB3 3
    assert schedule(7, every=3) == [None, 0, 1, 2, None, 3, 4, 5, None, 6, None]
    assert bracket(schedule(7, every=3)) == [(0, 1)] * 3 + [(1, 2)] * 3 + [(2, 3)]
    assert bracket(schedule(6, every=3)) == [(0, 1)] * 3 + [(1, 2)] * 3


def test_each_row_is_compared_with_the_sb3_runs_around_it(tmp_path, monkeypatch):
    # a machine that slows down: SB3 runs at 100, 80, 60 steps/s in turn; every engine row at 120
    import json
    from types import SimpleNamespace

    import qdp.bench.command as bench

    sb3_rates = iter([100.0, 80.0, 60.0])

    def fake_worker(spec):
        rate = next(sb3_rates) if spec["kind"] == "sb3" else 120.0
        return {"steps_per_s": [rate] * 3, "updates_per_s_per_seed": [rate] * 3, "peak_rss_mib": 1.0,
                "threads": spec["threads"], "dtype": spec.get("dtype", "float32"),
                "matmul_gflops": {"float32": 100.0, "bfloat16": 400.0}}

    monkeypatch.setattr(bench, "run_worker", fake_worker)
    monkeypatch.setattr(bench, "VARIANTS", (("float32", False, ""),))
    out = tmp_path / "bench.json"
    bench.main(SimpleNamespace(task="pendulum", seeds=[1, 2, 4, 8], quick=True, device="cpu", json=str(out)))
    rows = {r["run"]: r for r in json.loads(out.read_text())["rows"]}
    # rows 1-3 lie between the 100 and 80 runs (median 90), row 4 between 80 and 60 (median 70)
    assert [rows[f"qdp E={e}"]["ratio_to_sb3"] for e in (1, 2, 4, 8)] == pytest.approx([120 / 90] * 3 + [120 / 70])
    assert rows["SB3 TD3"]["steps_per_s"] == 80.0


def test_each_row_is_held_against_the_roofline_of_its_method_and_precision(tmp_path, monkeypatch):
    import json
    from types import SimpleNamespace

    import qdp.bench.command as bench

    # the machine's matmul rates as each SB3 run measures them: 100/400 GFLOP/s, then 60/240, then 100/400 again
    matmul = iter([(100.0, 400.0), (60.0, 240.0), (100.0, 400.0)] * 3)

    def fake_worker(spec):
        out = {"steps_per_s": [100.0], "updates_per_s_per_seed": [100.0], "peak_rss_mib": 1.0,
               "threads": spec["threads"], "dtype": spec.get("dtype", "float32")}
        if spec["kind"] == "sb3":
            out["matmul_gflops"] = dict(zip(("float32", "bfloat16"), next(matmul)))
        return out

    monkeypatch.setattr(bench, "run_worker", fake_worker)
    out = tmp_path / "bench.json"
    # quick: 3 variants x 2 methods = 6 rows; SB3 runs before row 0, after rows 2 and 5: rates 100, 60, 100
    bench.main(SimpleNamespace(task="walker2d", seeds=[1], quick=True, device="cpu", json=str(out), threads=2,
                               method=["td3", "qdp-hrl"]))
    data = json.loads(out.read_text())
    rows = {r["run"]: r for r in data["rows"]}
    assert data["threads"] == 2 and all(r["threads"] == 2 for r in rows.values())
    f32 = 100e9 / update_flops(17, 6, 256, 256, 2)
    assert rows["qdp E=1 comp"]["roofline_updates_per_s"] == pytest.approx(f32 * 0.8)  # median of 100 and 60
    assert rows["qdp-hrl E=1 comp"]["matmul_gflops"]["float32"] == pytest.approx(80.0)
    mixed = roofline(update_flops(17, 6, 256, 256, 2), update_flops(17, 6, 256, 256, 2, part="hidden"), 80, 320,
                     "bfloat16")
    assert rows["qdp E=1 bf16 comp"]["roofline_fraction"] == pytest.approx(100 / mixed)
    qdp = 80e9 / update_flops(17, 6, 256, 256, 2, advantage="q1")  # the advantage loss's products counted
    assert rows["qdp-hrl E=1 comp"]["roofline_updates_per_s"] == pytest.approx(qdp)


def test_whole_process_rows_are_plain_train_commands_between_two_sb3_runs(tmp_path, monkeypatch):
    import json
    import subprocess
    from types import SimpleNamespace

    import qdp.bench.command as bench

    rows = bench.whole_process_commands("walker2d", 20000, [1, 8], eager=True)
    assert [r[0] for r in rows] == ["SB3 TD3", "qdp E=1", "qdp E=8", "qdp E=1 eager", "qdp E=8 eager", "SB3 TD3"]
    assert [r[1] for r in rows] == [20000, 20000, 160000, 20000, 160000, 20000]
    default = rows[2][2]
    assert default[default.index("--seeds") + 1:default.index("--total-steps")] == [str(s) for s in range(8)]
    assert not any("compile" in a or "hidden_dtype" in a for a in default)  # the default path: no switches
    assert "td3.compile=false" in rows[3][2] and rows[0][2][-4:] == ["20000", "2000", "walker2d", "1"]
    assert all("threads=1" in r[2] for r in rows[1:-1])  # every engine row on the threads the SB3 rows get
    assert bench.whole_process_commands("walker2d", 20000, [1], eager=False, threads=2)[0][2][-1] == "2"

    walls = iter([10.0, 4.0, 16.0, 30.0])  # SB3 10 s, E=1 4 s, E=8 16 s, SB3 30 s

    def fake_run(argv, **kwargs):
        clock["now"] += next(walls)
        return subprocess.CompletedProcess(argv, 0, "", "")

    clock = {"now": 0.0}
    monkeypatch.setattr(bench.subprocess, "run", fake_run)
    monkeypatch.setattr(bench.time, "perf_counter", lambda: clock["now"])
    out = tmp_path / "whole.json"
    bench.main(SimpleNamespace(whole_process=True, task="walker2d", steps=20000, seeds=[1, 8], eager=False,
                               json=str(out)))
    ratios = {r["run"]: r["ratio_to_sb3"] for r in json.loads(out.read_text())["rows"]}
    sb3 = (2000 + 20000 / 30) / 2  # env steps/s, mean of the runs before and after
    assert ratios["qdp E=1"] == pytest.approx(5000 / sb3) and ratios["qdp E=8"] == pytest.approx(10000 / sb3)


def test_a_whole_process_row_that_fails_ends_in_its_own_one_line_error(tmp_path, monkeypatch):
    import subprocess
    from types import SimpleNamespace

    import qdp.bench.command as bench
    from qdp.errors import ConfigError

    def failing(argv, **kwargs):  # the child printed a traceback's last line, or qdp's own one-line error
        return subprocess.CompletedProcess(argv, 2, "", "Traceback ...\n  File x\nqdp: error: no room for the buffer\n")

    monkeypatch.setattr(bench.subprocess, "run", failing)
    with pytest.raises(ConfigError, match=r"bench row 'SB3 TD3' failed \(exit 2\): qdp: error: no room"):
        bench.main(SimpleNamespace(whole_process=True, task="pendulum", steps=10, seeds=[1], eager=False, json=None))


def test_bench_without_stable_baselines3_says_how_to_install_it(monkeypatch, capsys):
    import importlib.util

    from qdp.cli import main

    found = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "stable_baselines3" else
                        found(name, *a))
    assert main(["bench", "--quick"]) == 2
    err = capsys.readouterr().err
    assert "Stable-Baselines3" in err and ".[bench]" in err and len(err.strip().splitlines()) == 1
