"""`qdp bench`'s arithmetic and its engine worker (the SB3 rows need the `bench` extra, not tested here)."""

from qdp.bench import _worker_engine, bracket, update_flops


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
    assert bracket(7, every=3) == [(0, 1)] * 3 + [(1, 2)] * 3 + [(2, 3)]
    assert bracket(6, every=3) == [(0, 1)] * 3 + [(1, 2)] * 3
