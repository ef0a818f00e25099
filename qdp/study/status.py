"""`qdp status`: how far a study (a Snakemake run of config/*.yaml) is, from its results and job logs.

Snakemake prints nothing between a job's start and its end (tens of minutes for a training job); each
job's progress is in `logs/<name>/train_<task>_<method>_s<seeds>.log`, one line every 30 s:
``[task/method seeds 0,1,2] step 12000/40000 (58 steps/s) R_ep -152.3``. This reads those lines and the
finished runs' `episodes.csv`, and estimates the time left for the whole study from the measured rates.
"""

from __future__ import annotations

import re
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from qdp.engine.rundir import RunDir
from qdp.engine.travel import SUFFIX, header
from qdp.errors import ConfigError
from qdp.runfiles import work_dir
from qdp.study.design import StudyConfig
from qdp.study.layout import seed_tag

PROGRESS = re.compile(r"step (\d+)/(\d+) \((\d+(?:\.\d+)?) steps/s\)")
STALE_S = 180.0
"""A log with no new progress line for this long (lines come every 30 s) belongs to a job that is not running."""


@dataclass
class Job:
    """One training job of the study and what its files say about it."""

    task: str
    method: str
    seeds: list[int]
    total: int
    step: int = 0
    rate: float | None = None
    """Env steps per second (per seed: the seeds step in lockstep), measured; None if not known yet."""
    state: str = "waiting"
    """done, running, stopped (a log, but no progress for STALE_S: killed, or the study is not running), packed (its
    work folder packed for another machine: scripts/stop_replication.sh, `qdp pack`) or waiting."""
    seconds: float | None = None
    """done: the run's wall time; otherwise the estimated time left (None while no rate is known)."""
    after: str | None = None
    """The method whose runs of the same task this job waits for (a `match_advice` variant), if any."""

    @property
    def whole(self) -> float | None:
        """The job's whole time: measured if done, else its steps at its measured rate (or, not started, at the median
        rate of the most alike jobs measured: `_shapes`)."""
        if self.state == "done":
            return self.seconds
        if self.seconds is None:
            return None
        return self.seconds + (self.step / self.rate if self.rate else 0.0)

    @property
    def name(self) -> str:
        return f"{self.task}/{self.method} seeds {','.join(map(str, self.seeds))}"


def load_study(configfile: Path) -> StudyConfig:
    """The study config of a YAML file, with the schema's defaults for keys it leaves out."""
    if not configfile.is_file():
        raise ConfigError(f"no study config at {configfile} (e.g. config/config.yaml, config/ci.yaml)")
    try:
        data = yaml.safe_load(configfile.read_text()) or {}
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise ConfigError(f"{configfile} is not valid YAML ({str(err).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{configfile} is not a YAML mapping of study keys")
    return StudyConfig.from_dict(data)


def _last_progress(log: Path) -> tuple[int, int, float] | None:
    found = None
    for line in log.read_text(errors="replace").splitlines():
        match = PROGRESS.search(line)
        if match:
            found = int(match[1]), int(match[2]), float(match[3])
    return found


def _finished(run: Path, seeds: list[int]) -> tuple[int, float] | None:
    """(steps, wall seconds) of a completed run, from the last seed's episodes.csv; None if not complete."""
    episodes = RunDir.completion_marker(run, seeds)
    if not episodes.is_file():
        return None
    try:
        rows = [line.split(",") for line in episodes.read_text().splitlines()]
    except UnicodeDecodeError:
        raise ConfigError(f"{episodes} is not a text CSV file (not UTF-8); a run's episodes.csv is written by "
                          "`qdp train`: restore it from git or rerun that job") from None
    if len(rows) < 2:
        return None
    header, last = rows[0], rows[-1]
    try:
        return int(last[header.index("step")]), float(last[header.index("wall_time")])
    except (ValueError, IndexError):
        return None


def collect(study: StudyConfig, root: Path = Path("."), now: float | None = None) -> list[Job]:
    """Every training job of `study` with its state, step, rate and time (done or left), read under `root`."""
    now = time.time() if now is None else now
    jobs = []
    for task in study.tasks:
        total = study.steps_of(task)
        for method in study.methods:
            for group in study.seed_groups(task):
                job = Job(task, method, group, total, after=study.variants.get(method, {}).get("match_advice"))
                tag = seed_tag(group)
                log = root / "logs" / study.name / f"train_{task}_{method}_s{tag}.log"
                done = _finished(root / "results" / study.name / task / method, group)
                progress = _last_progress(log) if log.is_file() else None
                if done is not None:
                    job.state, job.step, job.seconds = "done", total, done[1]
                    job.rate = done[0] / done[1] if done[1] > 0 else None
                elif progress is not None:
                    job.step, _, job.rate = progress
                    job.state = "running" if now - log.stat().st_mtime < STALE_S else "stopped"
                elif log.is_file():
                    job.state = "running" if now - log.stat().st_mtime < STALE_S else "stopped"  # compiling
                packed = work_dir(root / "results" / study.name / task / method, group)
                packed = packed.with_name(packed.name + SUFFIX)
                if done is None and job.state != "running" and packed.is_file():
                    job.state, job.step = "packed", max(job.step, int(header(packed)["step"]))
                jobs.append(job)
    measured: dict[tuple, list[float]] = {}
    for job in jobs:
        if job.rate:
            for key in _shapes(job):
                measured.setdefault(key, []).append(job.rate)
    for job in jobs:
        if job.state != "done":
            known = [measured[key] for key in _shapes(job) if key in measured]
            rate = job.rate or (statistics.median(known[0]) if known else None)
            job.seconds = (job.total - job.step) / rate if rate else None
    return jobs


def _shapes(job: Job) -> tuple[tuple, ...]:
    """The jobs whose measured rate stands in for one not measured yet, most alike first: the same task, method and
    seeds per job; the same task and method; the same task (medians of each)."""
    return (job.task, job.method, len(job.seeds)), (job.task, job.method), (job.task,)


def duration(seconds: float | None) -> str:
    """'1 h 04 min', '7 min 12 s', '45 s' or '?'."""
    if seconds is None:
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    return f"{s // 60} min {s % 60:02d} s" if s >= 60 else f"{s} s"


def cluster_estimate(jobs: list[Job]) -> str | None:
    """How long the study's training would take with a core per job (a SLURM array at this machine's per-job
    times): its longest chain of jobs (a matched variant starts when its task's runs of the method it matches
    have all finished), and the core-hours of all jobs. None until every job's time is measured or estimated."""
    whole = [job.whole for job in jobs]
    if not jobs or any(w is None for w in whole):
        return None

    def chain(job: Job) -> float:
        before = [chain(j) for j in jobs if j.after is None and j.task == job.task and j.method == job.after]
        return job.whole + max(before, default=0.0)

    longest = max(jobs, key=chain)
    path = f"{longest.task}/{longest.after} then {longest.method}" if longest.after else longest.name
    return (f"with a core per job (e.g. a SLURM array, at these per-job times): ~{duration(chain(longest))}, "
            f"the longest chain ({path}); {sum(whole) / 3600:.1f} core-hours in all")


def task_hours(jobs: list[Job]) -> str:
    """The measured job-hours of each task's finished jobs (what a study's write-up records), with the count of
    jobs still to come."""
    parts = []
    for task in dict.fromkeys(job.task for job in jobs):
        mine = [job for job in jobs if job.task == task]
        done = [job.seconds for job in mine if job.state == "done" and job.seconds is not None]
        left = len(mine) - len(done)
        jobs_done = f"{len(done)} job" + ("" if len(done) == 1 else "s")
        parts.append(f"{task} {sum(done) / 3600:.1f} ({jobs_done}" + (f"; {left} to come)" if left else ")"))
    return "job-hours measured: " + ", ".join(parts)


def report(study: StudyConfig, jobs: list[Job], parallel: int) -> str:
    """The table `qdp status` prints, with the study's estimated time left at `parallel` jobs at a time."""
    counts = {state: sum(j.state == state for j in jobs) for state in ("done", "running", "stopped", "packed",
                                                                         "waiting")}
    lines = [f"study '{study.name}': {len(jobs)} training jobs: "
             + ", ".join(f"{n} {state}" for state, n in counts.items() if n)]
    width = max(len(j.name) for j in jobs) if jobs else 10
    lines.append(f"{'job':{width}s} {'step / total':>17s} {'steps/s':>8s}  state")
    for job in jobs:
        rate = f"{job.rate:8.0f}" if job.rate else f"{'-':>8s}"
        if job.state == "done":
            state = f"done in {duration(job.seconds)}"
        elif job.state == "waiting":
            state = "waiting" + (f" (~{duration(job.seconds)} of work)" if job.seconds is not None else "")
        else:
            state = f"{job.state}, ~{duration(job.seconds)} left"
        lines.append(f"{job.name:{width}s} {job.step:>8d}/{job.total:<8d} {rate}  {state}")
    lines.append(task_hours(jobs))
    cluster = cluster_estimate(jobs)
    if cluster:
        lines.append(cluster)
    left = [j for j in jobs if j.state != "done"]
    if not left:
        lines.append("all training jobs are done (the figures and the report follow in a few minutes)")
        return "\n".join(lines)
    known = [j.seconds for j in left if j.seconds is not None]
    unknown = len(left) - len(known)
    if not known:
        lines.append("time left: not known until a job of each task logs its rate (a line every 30 s)")
        return "\n".join(lines)
    # the jobs left share `parallel` cores; no job runs on two, so the longest one bounds the time too
    eta = max(sum(known) / parallel, max(known, default=0.0))
    note = f"; {unknown} job(s) of tasks with no measured rate yet not counted" if unknown else ""
    lines.append(f"time left for the training jobs: ~{duration(eta)} at {parallel} jobs at a time "
                 f"(from the measured steps/s{note}), then the figures and the report")
    return "\n".join(lines)


def main(configfile: str, jobs: int) -> int:
    study = load_study(Path(configfile))
    print(report(study, collect(study), jobs))
    return 0
