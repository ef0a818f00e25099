"""A run's work folder as one small file that can travel to another machine (git, a copy), and back.

A checkpoint (qdp.engine.checkpoint) holds B whole: s, a, r, s', terminated for every step, ~170 bytes a step on
Walker2d, so a run near its end checkpoints 150 MB. Every episode of a training run depends only on its reset seed
and its actions (qdp.tasks.make_env), so B's actions and the episode boundaries bring back the rest: `pack` keeps a,
drops s, r, s', terminated, stores B_h as the B rows it copies (the advised steps), with a digest of each episode's
dropped rows and the work folder's other files (config.json, the logs); `unpack` replays every episode on this
machine's envs, checks each against its digest, and writes the work folder with an ordinary checkpoint, which
`qdp train` resumes as it resumes any. A Walker2d PHRL run at 300k steps packs 56.0 MB into 9.9 MB.

Only a buffer that has not wrapped can be packed (its first episodes' actions would be gone): a run whose
total_steps exceed td3.buffer_size is refused by name.
"""

from __future__ import annotations

import fcntl
import hashlib
import io
import json
import lzma
import time
from pathlib import Path

import numpy as np
import torch

from qdp import runfiles
from qdp.engine import checkpoint
from qdp.errors import ConfigError
from qdp.files import write_bytes, write_json
from qdp.provenance import cpu_description

FORMAT = 1
MAGIC = b"qdp-travel 1\n"
"""A packed file's first bytes; then one JSON line (`header`: what it holds), then the lzma stream (its own check
guards it)."""

DROPPED = ("obs", "next_obs", "rew", "term")
"""B's fields that `unpack` brings back by replaying the episodes (B keeps `act`)."""

SUFFIX = ".travel"
"""A packed work folder's suffix: `.partial-s1` packs into `.partial-s1.travel`."""


def _episode_digest(obs, next_obs, rew, term) -> bytes:
    """8 bytes over one episode's rows of B's dropped fields (numpy arrays of those rows, float32)."""
    h = hashlib.blake2b(digest_size=8)
    for a in (obs, next_obs, rew, term):
        h.update(np.ascontiguousarray(a, dtype=np.float32).tobytes())
    return h.digest()


def _segments(work: Path, seeds, sizes: list[int], book: dict, step: int) -> list[np.ndarray]:
    """Per seed, the start steps of its episodes, the current one's last, then `step`: (episodes + 2,) int64.

    Finished episodes come from the seed's episodes.csv cut at the checkpoint's byte length `sizes[k]` (its rows
    `step` and `length`); the current one starts at the book's episode_start."""
    import pandas as pd

    out = []
    for k, seed in enumerate(seeds):
        path = runfiles.seed_dir(work, seed) / runfiles.EPISODES
        rows = pd.read_csv(io.BytesIO(path.read_bytes()[:sizes[k]]))
        if len(rows) != int(book["episode"][k]):
            raise ConfigError(f"{path} holds {len(rows)} episodes up to the checkpoint, the checkpoint counts "
                              f"{int(book['episode'][k])}: the folder is not one run's; it cannot be packed")
        starts = (rows["step"] - rows["length"]).to_numpy(np.int64)
        ends = rows["step"].to_numpy(np.int64)
        if len(starts) and (starts[0] != 0 or np.any(starts[1:] != ends[:-1])):
            raise ConfigError(f"{path}: its episodes do not follow one another from step 0; it cannot be packed")
        current = int(book["episode_start"][k])
        if (ends[-1] if len(ends) else 0) != current:
            raise ConfigError(f"{path} ends at step {ends[-1] if len(ends) else 0}, the checkpoint's episode starts at "
                              f"{current}: it cannot be packed")
        out.append(np.concatenate([starts, [current, step]]).astype(np.int64))
    return out


def _advised_rows(b_obs: np.ndarray, b_act: np.ndarray, pairs_obs: np.ndarray, pairs_act: np.ndarray):
    """The B rows (m,) int64 that B_h's pairs (m, ...) copy, in order, or None where they are not B rows.

    b_obs (n, obs_dim), b_act (n, act_dim); pairs_* likewise (m, ...). Rows are found by a 64-bit hash of their
    bytes and then compared exactly."""
    if len(pairs_obs) == 0:
        return np.zeros(0, dtype=np.int64)
    weights = np.random.default_rng(0).integers(1, 2**63, size=b_obs.shape[1] + b_act.shape[1],
                                                dtype=np.uint64) | np.uint64(1)

    def hashed(o, a):
        words = np.concatenate([o, a], axis=1).astype(np.float32).view(np.uint32).astype(np.uint64)
        return (words * weights).sum(axis=1)  # (wraps modulo 2**64)

    keys = hashed(b_obs, b_act)
    order = np.argsort(keys, kind="stable")
    wanted = hashed(pairs_obs, pairs_act)
    pos = np.searchsorted(keys[order], wanted)
    if np.any(pos >= len(keys)):
        return None
    rows = order[pos]
    if np.any(np.diff(rows) <= 0) or not (np.array_equal(b_obs[rows], pairs_obs)
                                          and np.array_equal(b_act[rows], pairs_act)):
        return None
    return rows.astype(np.int64)


def _valid_slots(ptr: int, size: int, slots: int) -> np.ndarray:
    """B_h's valid slots of one seed, oldest first: the `size` slots before `ptr` in a ring of `slots`."""
    return (ptr - size + np.arange(size)) % slots


def _not_training(work: Path) -> None:
    """A ConfigError if a process holds the work folder's lock (its checkpoint is about to move on)."""
    lock = work / runfiles.LOCK
    if not lock.exists():
        return
    with open(lock) as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(f"a process is training into {work}; stop it first (kill -TERM writes a checkpoint), "
                              "then pack") from None


def pack(work: Path, dest: Path) -> dict:
    """Pack the work folder `work` (holding a checkpoint) into the file `dest`; returns what it holds (step, sizes).

    The work folder is left as it was. A folder without a checkpoint, a damaged one, a wrapped B or logs that do not
    match the checkpoint are ConfigErrors naming the problem."""
    work = Path(work)
    path = work / runfiles.CHECKPOINT
    if not path.is_file():
        raise ConfigError(f"{work} holds no checkpoint ({runfiles.CHECKPOINT}); there is nothing to pack")
    _not_training(work)
    state = checkpoint.read_raw(path)
    config, parts, step = state["config"], state["parts"], int(state["step"])
    seeds = tuple(config["seeds"])
    buffer = parts["buffer"]
    if buffer["size"] != step or buffer["ptr"] != step:
        raise ConfigError(f"{path}: B has wrapped (step {step}, {buffer['size']} transitions kept): its first "
                          "episodes' actions are gone, so it cannot be packed; copy the folder whole instead")
    sizes = parts["logs"]["sizes"] if isinstance(parts["logs"], dict) else parts["logs"]
    segments = _segments(work, seeds, sizes[0], parts["episodes"], step)
    fields = {name: buffer[name].cpu().numpy() for name in DROPPED}
    digests = []
    for k, starts in enumerate(segments):
        digests.append([_episode_digest(*(fields[n][k, a:b] for n in DROPPED))
                        for a, b in zip(starts[:-1], starts[1:])])
    compact = dict(state)
    compact["parts"] = dict(parts, buffer={n: v for n, v in buffer.items() if n not in DROPPED})
    human = parts["advice"].get("human")
    if human is not None:
        packed = {"ptr": human["ptr"], "size": human["size"], "slots": human["obs"].shape[1], "rows": [], "raw": []}
        for k in range(len(seeds)):
            slots = _valid_slots(int(human["ptr"][k]), int(human["size"][k]), human["obs"].shape[1])
            pairs_obs, pairs_act = human["obs"][k, slots].cpu().numpy(), human["act"][k, slots].cpu().numpy()
            rows = _advised_rows(fields["obs"][k], buffer["act"][k].cpu().numpy(), pairs_obs, pairs_act)
            packed["rows"].append(rows)
            packed["raw"].append((pairs_obs, pairs_act) if rows is None else None)  # (a rule that stores other pairs)
        compact["parts"]["advice"] = dict(parts["advice"], human=packed)
    files = {str(p.relative_to(work)): p.read_bytes() for p in sorted(work.rglob("*"))
             if p.is_file() and p.name not in (runfiles.CHECKPOINT, runfiles.LOCK) and not p.name.endswith(".tmp")}
    payload = {"format": FORMAT, "state": compact, "segments": segments, "digests": digests, "files": files}
    raw = io.BytesIO()
    torch.save(payload, raw)
    head = {"task": config["task"], "method": config["method"], "seeds": list(seeds), "step": step,
            "total_steps": config["total_steps"], "cpu": cpu_description()}
    write_bytes(Path(dest), MAGIC + json.dumps(head).encode() + b"\n" + lzma.compress(raw.getvalue(), preset=6))
    return {"step": step, "seeds": seeds, "bytes": Path(dest).stat().st_size, "checkpoint_bytes": path.stat().st_size}


def header(src: Path) -> dict:
    """What a packed file holds without unpacking it: task, method, seeds, step, total_steps (a ConfigError names a
    file that is not one)."""
    with open(src, "rb") as f:
        magic, line = f.read(len(MAGIC)), f.readline(4096)
    try:
        if magic != MAGIC:
            raise ValueError
        return json.loads(line)
    except ValueError:
        raise ConfigError(f"{src} is not a packed work folder (written by `qdp pack`)") from None


def read(src: Path) -> dict:
    """A packed file's payload; a file that is not one, or damaged, is a ConfigError naming it."""
    header(src)
    data = Path(src).read_bytes()
    start = data.index(b"\n", len(MAGIC)) + 1
    try:
        payload = torch.load(io.BytesIO(lzma.decompress(data[start:])), weights_only=False)
    except (lzma.LZMAError, EOFError, RuntimeError) as err:
        raise ConfigError(f"{src} is damaged ({type(err).__name__}: {err}); pack the work folder again") from None
    if payload.get("format") != FORMAT:
        raise ConfigError(f"{src} has format {payload.get('format')}, this code reads {FORMAT}")
    return payload


def replay(card, config: dict, act: np.ndarray, segments: list[np.ndarray], digests: list, progress=None) -> dict:
    """B's dropped fields brought back by replaying every episode: act (E, n, act_dim) -> {name: (E, n, ...)}.

    Each episode is reset with its seed and stepped with its actions on this machine's env (`EnvGroup.replay_episode`:
    the rows as the training loop stores them); an episode whose rows differ from its digest is a ConfigError (this
    machine's env does not reproduce the run's)."""
    from qdp.engine.envs import EnvGroup, training_render_mode

    seeds = tuple(config["seeds"])
    E, n = act.shape[0], act.shape[1]
    group = EnvGroup(card, seeds, render_mode=training_render_mode(config["advice"]["advisor"]))
    out = {"obs": np.zeros((E, n, group.obs_dim), np.float32), "next_obs": np.zeros((E, n, group.obs_dim), np.float32),
           "rew": np.zeros((E, n), np.float32), "term": np.zeros((E, n), np.float32)}
    try:
        for k, starts in enumerate(segments):
            for episode, (a, b) in enumerate(zip(starts[:-1], starts[1:])):
                for j, row in enumerate(group.replay_episode(k, episode, act[k, a:b]), start=a):
                    out["obs"][k, j], out["next_obs"][k, j], out["rew"][k, j], out["term"][k, j] = row
                rows = (out[name][k, a:b] for name in DROPPED)
                if _episode_digest(*rows) != digests[k][episode]:
                    raise ConfigError(f"seed {seeds[k]}'s episode {episode} (steps {a}-{b}) replays differently on "
                                      "this machine than where it was packed (its env is not bit-identical here); "
                                      "resume the run on the machine that packed it, or train it again")
                if progress is not None:
                    progress(k, int(b))
    finally:
        group.close()
    return out


def unpack(src: Path, work: Path, card=None, progress=None) -> dict:
    """Write the work folder `work` back from the packed file `src` (replaying B); returns step, seeds, seconds.

    `work` must not exist yet or be empty (nothing there is overwritten); card: the run's task card (default: the
    packed config's task)."""
    from qdp.tasks import get_card

    work = Path(work)
    if work.exists() and any(work.iterdir()):
        raise ConfigError(f"{work} exists and is not empty; unpack into a new folder (nothing there is overwritten)")
    start = time.monotonic()
    payload = read(src)
    state = payload["state"]
    config, parts = state["config"], state["parts"]
    card = card or get_card(config["task"])
    buffer = parts["buffer"]
    act = buffer["act"].cpu().numpy()
    fields = replay(card, config, act, payload["segments"], payload["digests"], progress)
    full = dict(state)
    full["parts"] = dict(parts, buffer=dict(buffer, **{n: torch.from_numpy(fields[n]) for n in DROPPED}))
    human = parts["advice"].get("human")
    if human is not None:
        E, slots = len(config["seeds"]), human["slots"]
        obs = torch.zeros(E, slots, fields["obs"].shape[2])
        actions = torch.zeros(E, slots, act.shape[2])
        for k in range(E):
            where = torch.from_numpy(_valid_slots(int(human["ptr"][k]), int(human["size"][k]), slots))
            rows = human["rows"][k]
            pairs = (fields["obs"][k, rows], act[k, rows]) if rows is not None else human["raw"][k]
            obs[k, where], actions[k, where] = torch.from_numpy(pairs[0]), torch.from_numpy(pairs[1])
        full["parts"]["advice"] = dict(parts["advice"], human={"obs": obs, "act": actions, "ptr": human["ptr"],
                                                               "size": human["size"]})
    for name, data in payload["files"].items():
        write_bytes(work / name, data)
    moved = {"step": int(state["step"]), "packed_on": header(src).get("cpu", "not recorded"),
             "unpacked_on": cpu_description(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    _record_move(work / runfiles.RECORD, moved)
    checkpoint.write_state(work / runfiles.CHECKPOINT, full)
    return {"step": int(state["step"]), "seeds": tuple(config["seeds"]), "seconds": time.monotonic() - start,
            **{k: moved[k] for k in ("packed_on", "unpacked_on")}}


def _record_move(record: Path, moved: dict) -> None:
    """Add a move to the run's record (config.json's `moves`, which publishing copies beside the logs): from which
    step on, and on which CPU, the run trained after it travelled."""
    data = json.loads(record.read_text())
    data["moves"] = data.get("moves", []) + [moved]
    write_json(record, data)
