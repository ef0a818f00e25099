"""`qdp status`: job states, rates and the time left, read from a study's logs and finished runs."""

import os
import statistics
import time

from qdp.study.status import collect, duration, load_study, report


def _study(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text("name: t\ntasks: [pendulum]\nmethods: [td3, qdp-hrl]\nseeds: [0, 1]\nseed_group: 1\n"
                    "steps: {pendulum: 1000}\n")
    return load_study(path)


def _log(tmp_path, name, *lines, age=0.0):
    path = tmp_path / "logs" / "t" / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    os.utime(path, (time.time() - age, time.time() - age))


def test_states_rates_and_time_left(tmp_path):
    study = _study(tmp_path)
    done = tmp_path / "results" / "t" / "pendulum" / "td3" / "seed0"
    done.mkdir(parents=True)
    (done / "episodes.csv").write_text("episode,step,return,wall_time\n1,200,-1,4.0\n5,1000,-1,20.0\n")
    _log(tmp_path, "train_pendulum_td3_s1.log", "[pendulum/td3 seeds 1] step 300/1000 (20 steps/s) R_ep -1",
         "[pendulum/td3 seeds 1] step 600/1000 (40 steps/s) R_ep -1")
    _log(tmp_path, "train_pendulum_qdp-hrl_s0.log", "[pendulum/qdp-hrl seeds 0] step 500/1000 (10 steps/s) R_ep -1",
         age=600)
    jobs = {(j.method, j.seeds[0]): j for j in collect(study, tmp_path)}
    assert (jobs["td3", 0].state, jobs["td3", 0].seconds, jobs["td3", 0].rate) == ("done", 20.0, 50.0)
    assert (jobs["td3", 1].state, jobs["td3", 1].step, jobs["td3", 1].seconds) == ("running", 600, 10.0)
    assert (jobs["qdp-hrl", 0].state, jobs["qdp-hrl", 0].seconds) == ("stopped", 50.0)  # last line 10 min ago
    # no log yet: the rate of its own method's job (10 steps/s), not the task's median (40)
    assert (jobs["qdp-hrl", 1].state, jobs["qdp-hrl", 1].seconds) == ("waiting", 1000 / 10)
    text = report(study, list(jobs.values()), parallel=2)
    assert "4 training jobs: 1 done, 1 running, 1 stopped, 1 waiting" in text
    # (10 + 50 + 100) / 2 = 80 s of work per core, but the waiting job alone needs 100 s
    assert "time left for the training jobs: ~1 min 40 s at 2 jobs" in text
    assert "pendulum/td3 seeds 1" in text and "running, ~10 s left" in text
    assert "job-hours measured: pendulum 0.0 (1 job; 3 to come)" in text


def test_nothing_measured_yet_says_so(tmp_path):
    study = _study(tmp_path)
    text = report(study, collect(study, tmp_path), parallel=2)
    assert "4 waiting" in text and "not known until" in text


def test_durations():
    assert [duration(x) for x in (None, 45, 432, 3840)] == ["?", "45 s", "7 min 12 s", "1 h 04 min"]


def test_cluster_estimate_is_the_longest_chain_of_jobs(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text("name: t\ntasks: [pendulum]\nmethods: [td3, qdp-hrl, phrl-matched]\nseeds: [0, 1]\n"
                    "seed_group: 1\nsteps: {pendulum: 1000}\n"
                    "variants: {phrl-matched: {method: phrl, match_advice: qdp-hrl}}\n")
    study = load_study(path)
    for method, seed, wall in [("td3", 0, 50.0), ("td3", 1, 70.0), ("qdp-hrl", 0, 30.0), ("qdp-hrl", 1, 40.0),
                               ("phrl-matched", 0, 35.0)]:
        run = tmp_path / "results" / "t" / "pendulum" / method / f"seed{seed}"
        run.mkdir(parents=True)
        (run / "episodes.csv").write_text(f"episode,step,return,wall_time\n5,1000,-1,{wall}\n")
    jobs = collect(study, tmp_path)
    matched = [j for j in jobs if j.method == "phrl-matched"]
    assert [j.after for j in matched] == ["qdp-hrl", "qdp-hrl"]
    # phrl-matched seed 1 has no log: its seed 0's rate, 1000 steps / 35 s -> 35 s of work, not started
    assert matched[1].whole == 35.0
    text = report(study, jobs, parallel=2)
    # td3 seed 1 alone takes 70 s, but phrl-matched seed 1 waits for both qdp-hrl jobs: 40 s + 35 s = 75 s
    assert "with a core per job (e.g. a SLURM array, at these per-job times): ~1 min 15 s, the longest chain " \
           "(pendulum/qdp-hrl then phrl-matched)" in text
    assert f"{(50 + 70 + 30 + 40 + 35 + 35) / 3600:.1f} core-hours in all" in text
    assert f"job-hours measured: pendulum {(50 + 70 + 30 + 40 + 35) / 3600:.1f} (5 jobs; 1 to come)" in text


def test_a_job_not_started_takes_the_rate_of_the_most_alike_jobs(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text("name: t\ntasks: [pendulum]\nmethods: [td3, phrl]\nseeds: [0, 1, 2, 3, 4]\n"
                    "seed_group: 3\nsteps: {pendulum: 1000}\n")  # groups 0-2 and 3-4
    study = load_study(path)
    for method, wall in [("td3", 50.0), ("phrl", 20.0)]:
        run = tmp_path / "results" / "t" / "pendulum" / method / "seed2"
        run.mkdir(parents=True)
        (run / "episodes.csv").write_text(f"episode,step,return,wall_time\n5,1000,-1,{wall}\n")
    _log(tmp_path, "train_pendulum_td3_s3_4.log", "[pendulum/td3 seeds 3,4] step 500/1000 (25 steps/s) R_ep -1",
         age=600)  # stopped
    jobs = {(j.method, tuple(j.seeds)): j for j in collect(study, tmp_path)}
    assert jobs["phrl", (3, 4)].seconds == 20.0  # phrl's 3-seed rate: no 2-seed phrl job measured
    assert jobs["td3", (3, 4)].seconds == 500 / 25  # its own rate
    other = tmp_path / "other.yaml"
    other.write_text("name: t\ntasks: [pendulum]\nmethods: [td3, phrl, qdp-hrl]\nseeds: [0, 1, 2]\n"
                     "seed_group: 3\nsteps: {pendulum: 1000}\n")
    jobs = {j.method: j for j in collect(load_study(other), tmp_path)}
    # qdp-hrl has no measured job: the task's median of td3 (20 steps/s) and phrl (50)
    assert jobs["qdp-hrl"].seconds == 1000 / statistics.median([1000 / 50, 1000 / 20])


def test_no_cluster_estimate_while_a_jobs_time_is_unknown(tmp_path):
    study = _study(tmp_path)
    assert "core per job" not in report(study, collect(study, tmp_path), parallel=2)


def test_a_packed_job_shows_its_packed_step(tmp_path):
    # scripts/stop_replication.sh leaves a job as results/<study>/<task>/<method>/.partial-s<seeds>.travel
    from qdp.engine.travel import MAGIC

    study = _study(tmp_path)
    method = tmp_path / "results" / "t" / "pendulum" / "qdp-hrl"
    method.mkdir(parents=True)
    (method / ".partial-s1.travel").write_bytes(MAGIC + b'{"task": "pendulum", "method": "qdp-hrl", "seeds": [1], '
                                                        b'"step": 400, "total_steps": 1000}\n' + b"(lzma)")
    _log(tmp_path, "train_pendulum_qdp-hrl_s0.log", "[pendulum/qdp-hrl seeds 0] step 500/1000 (10 steps/s) R_ep -1")
    jobs = {(j.method, j.seeds[0]): j for j in collect(study, tmp_path)}
    assert (jobs["qdp-hrl", 1].state, jobs["qdp-hrl", 1].step, jobs["qdp-hrl", 1].seconds) == ("packed", 400, 60.0)
    assert "1 running, 1 packed, 2 waiting" in report(study, list(jobs.values()), parallel=2)
