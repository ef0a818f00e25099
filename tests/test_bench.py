"""`qdp bench`'s arithmetic and its engine worker (the SB3 rows need the `bench` extra, not tested here)."""

import pytest

from qdp.bench import _worker_engine, bracket, schedule, update_flops


def test_update_flops_by_hand():
    # obs 1, act 1, hidden 2, batch 1: actor 2*(1*2 + 2*2 + 2*1) = 16, critic 2*(2*2 + 2*2 + 2*1) = 20
    # critic step 16 + 2*20 + 2*20*3 = 176; actor step 16*3 + 20*2 = 88, every 2nd update
    assert update_flops(1, 1, 2, 1, 2) == 176 + 88 / 2


def test_engine_worker_times_each_window_over_all_seeds():
    out = _worker_engine("pendulum", seeds=2, warm=3, measure=4, repeats=2, threads=1, device="cpu",
                         method="td3", dtype="float32", compile=False)
    assert len(out["steps_per_s"]) == 2
    assert all(abs(s - 2 * u) < 1e-9 for s, u in zip(out["steps_per_s"], out["updates_per_s_per_seed"]))


def test_each_engine_row_is_bracketed_by_the_sb3_runs_around_it():
    # SB3 runs 0 | rows 0 1 2 | SB3 1 | rows 3 4 5 | SB3 2 | row 6 | SB3 3
    assert schedule(7, every=3) == [None, 0, 1, 2, None, 3, 4, 5, None, 6, None]
    assert bracket(schedule(7, every=3)) == [(0, 1)] * 3 + [(1, 2)] * 3 + [(2, 3)]
    assert bracket(schedule(6, every=3)) == [(0, 1)] * 3 + [(1, 2)] * 3


def test_each_row_is_compared_with_the_sb3_runs_around_it(tmp_path, monkeypatch):
    # a machine that slows down: SB3 runs at 100, 80, 60 steps/s in turn; every engine row at 120
    import json
    from types import SimpleNamespace

    import qdp.bench as bench

    sb3_rates = iter([100.0, 80.0, 60.0])

    def fake_worker(spec):
        rate = next(sb3_rates) if spec["kind"] == "sb3" else 120.0
        return {"steps_per_s": [rate] * 3, "updates_per_s_per_seed": [rate] * 3, "peak_rss_mib": 1.0}

    monkeypatch.setattr(bench, "_run_worker", fake_worker)
    monkeypatch.setattr(bench, "matmul_gflops", lambda threads: 100.0)
    monkeypatch.setattr(bench, "VARIANTS", (("float32", False, ""),))
    out = tmp_path / "bench.json"
    bench.main(SimpleNamespace(task="pendulum", seeds=[1, 2, 4, 8], quick=True, device="cpu", json=str(out)))
    rows = {r["run"]: r for r in json.loads(out.read_text())["rows"]}
    # rows 1-3 lie between the 100 and 80 runs (median 90), row 4 between 80 and 60 (median 70)
    assert [rows[f"qdp E={e}"]["ratio_to_sb3"] for e in (1, 2, 4, 8)] == pytest.approx([120 / 90] * 3 + [120 / 70])
    assert rows["SB3 TD3"]["steps_per_s"] == 80.0
