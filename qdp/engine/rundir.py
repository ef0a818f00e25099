"""Where a run lives: ``<out>/.partial-s<seeds>/`` (its lock, config.json, CSV logs and checkpoint) while it
trains, then ``<out>/seed<k>/`` once it publishes, so declared outputs appear whole or not at all."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from pathlib import Path

from qdp import runfiles
from qdp.engine.checkpoint import config_differences
from qdp.engine.runlog import EPISODE_COLUMNS, EVAL_COLUMNS, EVAL_RETURN_COLUMNS, CsvLog
from qdp.errors import ConfigError
from qdp.files import write_bytes, write_json


class AlreadyComplete(Exception):
    """The run was completed before this one took the folder's lock (by another process, or here: an interrupted
    publish was finished); its message says which."""


def _move(src: Path, dst: Path) -> None:
    """One publish step: rename `src` onto `dst`; done already (a rerun after a fault) when only `dst` exists."""
    if src.exists():
        os.replace(src, dst)
    elif not dst.exists():
        raise ConfigError(f"publishing {dst}: neither it nor {src} exists; the work folder was changed by hand")


def _copy(src: Path, dst: Path) -> None:
    """One publish step: an atomic copy (a full disk leaves the old `dst` or none, never half of one)."""
    write_bytes(dst, src.read_bytes())


class RunDir:
    """The work folder of one seed group (several groups can fill one method folder) and its logs."""

    def __init__(self, out: Path, seeds: tuple[int, ...], extra_columns: list[str] | tuple = ()):
        """extra_columns: episodes.csv's columns after the standard ones (a plugin rule's per-episode logs)."""
        self.out, self.seeds = Path(out), seeds
        self.partial = runfiles.work_dir(self.out, seeds)
        columns = EPISODE_COLUMNS + list(extra_columns)
        self.episode_logs = [CsvLog(runfiles.seed_dir(self.partial, s) / runfiles.EPISODES, columns) for s in seeds]
        self.eval_logs = [CsvLog(runfiles.seed_dir(self.partial, s) / runfiles.EVALS, EVAL_COLUMNS) for s in seeds]
        self.eval_return_logs = [CsvLog(runfiles.seed_dir(self.partial, s) / runfiles.EVAL_RETURNS, EVAL_RETURN_COLUMNS)
                                 for s in seeds]
        self._lock = None

    @property
    def checkpoint(self) -> Path:
        return self.partial / runfiles.CHECKPOINT

    @staticmethod
    def completion_marker(out: Path, seeds) -> Path:
        """The file whose presence says `out` holds the published run of `seeds`: the last seed's episodes.csv
        (published last). The one spelling of it: the CLI, pretraining and `qdp status` ask here."""
        return runfiles.seed_dir(out, seeds[-1]) / runfiles.EPISODES

    def completed(self) -> bool:
        """`out` holds this group's published run."""
        return self.completion_marker(self.out, self.seeds).exists()

    def lock(self, skip_if_complete: bool) -> None:
        """Hold the folder until the process ends. Under the lock: a publish journal left by an interrupted publish is
        finished (AlreadyComplete: nothing to train); with `skip_if_complete`, a run completed meanwhile (it
        published and removed the work folder and its lock file) raises AlreadyComplete."""
        self.partial.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.partial / runfiles.LOCK, "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(f"another process is training into {self.partial}; wait for it or stop it") from None
        if self.journal.exists():  # trained, and its publish was interrupted: finish it, train nothing
            self.finish_publish()
            raise AlreadyComplete(f"{self.out}: finished publishing the trained run an interrupted publish left")
        if skip_if_complete and self.completed():
            raise AlreadyComplete(f"{self.out} was completed by another process meanwhile")

    def start(self, meta: dict) -> None:
        """A fresh run: its record, and logs back to their headers (a killed attempt's rows must not stay)."""
        write_json(self.partial / runfiles.RECORD, meta)
        for log in self.logs:
            log.reset()

    @property
    def groups(self) -> list[list[CsvLog]]:
        """The logs by kind, in the order a checkpoint records their sizes."""
        return [self.episode_logs, self.eval_logs, self.eval_return_logs]

    @property
    def logs(self) -> list[CsvLog]:
        return sum(self.groups, [])

    def state_dict(self) -> dict:
        """The logs' byte lengths and the SHA-256 of those bytes, forced to disk first (the checkpoint that records
        them must not outlive them)."""
        for log in self.logs:
            log.sync()
        sizes = [[log.size() for log in group] for group in self.groups]
        logs = zip(self.logs, sum(sizes, []))
        return {"sizes": sizes, "sha256": [log.digest(size) for log, size in logs]}

    def load_state_dict(self, state: dict | list) -> None:
        """Drop the rows written after the checkpoint. A log shorter than the checkpoint says it was (its rows are
        gone: resuming would log episodes that are not there), or whose checkpointed rows changed (a damaged or
        edited file), is a ConfigError naming it. (Checkpoints before 2026-12-17 hold the sizes alone; those before
        2026-12-24 no eval_returns.csv sizes: that log of a run resumed from one starts at the resume.)"""
        sizes, digests = (state, None) if isinstance(state, list) else (state["sizes"], state["sha256"])
        for group in self.groups[len(sizes):]:  # a log the checkpoint predates starts afresh at the resume
            for log in group:
                log.reset()
        short = [f"{log.path} ({log.size()} < {size} bytes)" for log, size in zip(self.logs, sum(sizes, []))
                 if log.size() < size]
        if short:
            raise ConfigError(f"checkpoint {self.checkpoint} records more log rows than {', '.join(short)} holds; "
                              f"the logs were cut after the checkpoint was written: delete {self.partial} to start "
                              "over")
        changed = [str(log.path) for log, size, digest in zip(self.logs, sum(sizes, []), digests or [])
                   if log.digest(size) != digest]
        if changed:
            raise ConfigError(f"{', '.join(changed)}: the rows the checkpoint {self.checkpoint} covers have changed "
                              f"since it was written (damaged or edited); restore the file or delete {self.partial} "
                              "to start over")
        for logs, group in zip(self.groups, sizes):  # (zip: the groups the checkpoint records)
            for log, size in zip(logs, group):
                log.truncate_to(size)

    def check_record(self, config: dict) -> None:
        """The work folder's config.json (what publish copies beside the logs) must record the checkpoint's run
        `config` (a `to_dict` config; execution keys may differ), else a ConfigError naming the file."""
        path = self.partial / runfiles.RECORD
        try:
            saved = json.loads(path.read_text())["config"]
            diff = config_differences(saved, json.loads(json.dumps(config)))  # tuples as JSON lists
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            raise ConfigError(f"{path} is missing or unreadable; it is the run's record that publishing copies beside "
                              f"the logs: restore it, or delete {self.partial} to start over") from None
        if diff:
            raise ConfigError(f"{path} records another config than the checkpoint beside it (differs in: "
                              f"{', '.join(diff)}): restore it, or delete {self.partial} to start over")

    def check_completed(self, config, expert: str | Path | None = None) -> None:
        """The published run in `out` must be of RunConfig `config` (execution keys may differ) and, if `expert`
        names a file, advised by that file; else a ConfigError naming what differs."""
        from qdp.config import to_dict
        from qdp.files import file_sha256

        # this group's own record (out/config.json is the last seed group's)
        record = runfiles.seed_dir(self.out, self.seeds[-1]) / runfiles.RECORD
        try:
            written = json.loads(record.read_text())
            saved = written["config"]
        except (OSError, ValueError, KeyError, TypeError):
            raise ConfigError(f"{self.out} holds a completed run without a readable {record.name}; use --force to "
                              "train it again or another --out") from None
        diff = config_differences(saved, json.loads(json.dumps(to_dict(config))))  # tuples as JSON lists
        if diff:
            raise ConfigError(f"{self.out} holds a completed run of another config (differs in: {', '.join(diff)}); "
                              "use --force to replace it or another --out")
        if expert and config.advice.query_rule != "never" and Path(expert).is_file() and \
                written.get("expert_sha256") != file_sha256(expert):
            raise ConfigError(f"{self.out} holds a completed run advised by another expert file than {expert} "
                              "(SHA-256 differs); use --force to replace it or another --out")

    @property
    def journal(self) -> Path:
        """Written when the run is trained and publishing starts: the files to publish, per seed."""
        return self.partial / runfiles.JOURNAL

    def publish(self) -> None:
        """Publish the trained run, as one step that a rerun finishes: first the journal (the files of each seed:
        final.pt, the logs, a person's advice log), then each seed's files and config.json, then out/config.json,
        then each seed's episodes.csv (the last seed's marks completion), then the work folder goes. Every step
        is a rename or an atomic copy, so a fault (a kill, a full disk) at any point leaves a journal that the
        same command finishes (`lock` calls `finish_publish`) without training again."""
        if not self.journal.exists():
            files = {str(s): sorted(p.name for p in runfiles.seed_dir(self.partial, s).iterdir() if p.is_file()
                                    and p.name != runfiles.EPISODES) for s in self.seeds}
            write_json(self.journal, {"seeds": list(self.seeds), "files": files})
        self.finish_publish()

    def finish_publish(self) -> None:
        """Carry out the journal's publish from wherever an interrupted one stopped (each step is idempotent)."""
        try:
            files = json.loads(self.journal.read_text())["files"]
        except (OSError, ValueError, KeyError, TypeError):
            raise ConfigError(f"{self.journal} (the list of files an interrupted publish left to move) is damaged; "
                              f"move the files of {self.partial} to {self.out} by hand, or delete {self.partial} to "
                              "train again") from None
        record = self.partial / runfiles.RECORD
        for seed in self.seeds:
            dest, work = runfiles.seed_dir(self.out, seed), runfiles.seed_dir(self.partial, seed)
            dest.mkdir(parents=True, exist_ok=True)
            for name in files[str(seed)]:
                _move(work / name, dest / name)
            _copy(record, dest / runfiles.RECORD)
        _copy(record, self.out / runfiles.RECORD)
        for seed in self.seeds:
            name = runfiles.EPISODES
            _move(runfiles.seed_dir(self.partial, seed) / name, runfiles.seed_dir(self.out, seed) / name)
        shutil.rmtree(self.partial)

    def close(self) -> None:
        if self._lock is not None:
            self._lock.close()  # releases the folder lock
            self._lock = None
