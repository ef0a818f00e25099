"""A person advising, played by a script (tests/scripted_person.py: the shipped expert behind a virtual gamepad):
the demo recording and the session check of issue 32.

Demo (default): QDP-HRL on LunarLander with a scripted person, first in pause pace (it answers prompts and
accepts every third agent's proposal), then in take-over pace (it holds SHIFT and steers when a banner goes up);
a sample of the window's pictures (prompts, accepts, take-overs and the motion between) becomes a GIF.
Session (--minutes M): one pace for M minutes of wall clock at the default pacing; prints prompts per minute
(overall and the most in any 60 s), what the pacing suppressed, take-over steps and the advice they gave, and
saves the window every few seconds. Without --window it draws into pygame's dummy driver (no display needed);
with it, the window opens on $DISPLAY (e.g. under `xvfb-run -a`).

Usage: python scripts/human_demo.py [--task lunarlander] [--steps 1500] [--frames 24] [--out docs/human_demo.gif]
       python scripts/human_demo.py --minutes 10 [--pace pause|takeover] [--window] [--shots DIR] [--replay]
"""

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))  # the scripted person: a test stand-in


def _config(task: str, steps: int, pace: str, **extra):
    from qdp.config import make_config

    return make_config({"task": task, "method": "qdp-hrl", "seeds": (0,), "total_steps": steps, "eval_every": 0,
                        "eval_episodes": 1, "td3.compile": False, "td3.hidden_dtype": "float32",
                        "advice.advisor": "human", "advice.human_pace": pace, **extra})


def _run(config, card, folder: Path, shots: Path | None, every: int, minutes: float = 0.0, **person):
    """Train with a scripted person; returns (trainer, person). `minutes`: stop after that much wall clock."""
    from qdp.engine.policy_io import load_policy
    from qdp.engine.train import Trainer
    from qdp.files import ROOT
    from qdp.tasks import env_dims
    from scripted_person import ScriptedPerson, human_of

    trainer = Trainer(config, card, folder)
    human = human_of(trainer)
    human.screen.record, human.screen.record_every = shots, every
    expert = load_policy(ROOT / "experts" / card.id / "expert.pt", card.id, *env_dims(card))
    scripted = ScriptedPerson(trainer, expert, **person)
    if minutes:
        def stop():
            trainer.finish_early = True
        threading.Timer(minutes * 60.0, stop).start()
    scripted.train()
    return trainer, scripted


def session(args, card) -> None:
    """--minutes: a long scripted session at the default pacing, and its numbers."""
    import numpy as np
    import pandas as pd

    from qdp.engine.advice.log import read_advice_log
    from qdp.runfiles import ADVICE_LOG, EPISODES
    from qdp.tasks import env_dims

    folder = Path(args.folder or tempfile.mkdtemp(prefix="qdp-session-"))
    shots = Path(args.shots) if args.shots else folder / "shots"
    shots.mkdir(parents=True, exist_ok=True)
    config = _config(args.task, 10**7, args.pace)
    fps = 50 if args.task == "lunarlander" else 30
    start = time.time()
    trainer, person = _run(config, card, folder / "run", shots, every=fps * 5, minutes=args.minutes,
                           delay=args.delay, accept_every=3 if args.pace == "pause" else 0)
    wall = time.time() - start
    log = read_advice_log(folder / "run" / "seed0" / ADVICE_LOG, *env_dims(card))
    how = log["how"]
    shown = np.isin(how, ["answer", "accepted", "declined", "timeout", "banner"])
    times = log["prompt_time"][shown]
    busiest = max((((times >= t) & (times < t + 60)).sum() for t in times), default=0)
    episodes = pd.read_csv(folder / "run" / "seed0" / EPISODES)
    out = {"task": args.task, "pace": args.pace, "minutes": round(wall / 60, 2), "env_steps": trainer.step,
           "episodes": len(episodes), "gate_asked": int(episodes["queries"].sum()),
           "prompts_shown": int(shown.sum()), "prompts_per_minute": round(shown.sum() / (wall / 60), 2),
           "most_in_any_60s": int(busiest), "paced": int((how == "paced").sum()),
           "answered": int((how == "answer").sum()), "accepted": int((how == "accepted").sum()),
           "takeover_steps": int((how == "takeover").sum()), "advised": int(episodes["advice"].sum()),
           "b_h": int(trainer.b_h.size[0]), "pictures": len(list(shots.glob("*.png"))), "folder": str(folder)}
    if args.replay:
        out["replay"] = replay_matches(folder, card, args.pace, trainer.step)
    print(json.dumps(out, indent=1))


def replay_matches(folder: Path, card, pace: str, steps: int) -> str:
    """Replay the session's advice log to the step it stopped at; its logs must equal the session's."""
    import pandas as pd

    from qdp.engine.train import Trainer
    from qdp.runfiles import ADVICE_LOG, EPISODES, EVALS

    log = folder / "run" / "seed0" / ADVICE_LOG
    config = _config(card.id, steps, pace, **{"advice.advisor": "replay", "advice.advice_log": str(log)})
    replay = Trainer(config, card, folder / "replay")
    replay.run()
    replay.close()
    for name in (EPISODES, EVALS):
        ours = pd.read_csv(folder / "replay" / "seed0" / name).drop(columns="wall_time")
        theirs = pd.read_csv(folder / "run" / "seed0" / name).drop(columns="wall_time")
        pd.testing.assert_frame_equal(ours, theirs, check_exact=True)
    if (folder / "replay" / "seed0" / ADVICE_LOG).read_bytes() != log.read_bytes():
        raise SystemExit("replay: its advice log differs from the session's")
    return f"identical ({steps} steps: episodes.csv, evals.csv, advice_log.csv)"


def demo(args, card) -> None:
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        shots = tmp / "shots"
        shots.mkdir()
        quick = {"advice.human_fps": 200.0, "advice.human_break": 0.3}  # the GIF shows every 10th picture
        _, paused = _run(_config(args.task, args.steps, "pause", **quick), card, tmp / "pause", shots, every=10,
                         delay=0.3, accept_every=3)
        takeover_shots = tmp / "takeover"
        takeover_shots.mkdir()
        _, took = _run(_config(args.task, args.steps, "takeover", **quick), card, tmp / "takeover", takeover_shots,
                       every=10, delay=0.3, hold=40)
        pictures = sorted(shots.glob("*.png"), key=lambda p: p.stat().st_mtime)
        pictures += sorted(takeover_shots.glob("*.png"), key=lambda p: p.stat().st_mtime)
        if not pictures:
            raise SystemExit("nothing drawn in this run: nothing to record")
        events = [p for p in pictures if not p.name.startswith("frame")]  # every prompt and take-over, in order,
        motion = [p for p in pictures if p.name.startswith("frame")]      # with the motion sampled in between
        count = max(min(args.frames, len(pictures)) - len(events), 0)
        sample = {motion[round(i * (len(motion) - 1) / max(count - 1, 1))] for i in range(count)} if motion else set()
        pick = [p for p in pictures if p in sample or p in events]
        frames = [Image.open(p).convert("RGB") for p in pick]
        frames = [f.resize((f.width * 2 // 3, f.height * 2 // 3)) for f in frames]
        frames[0].save(args.out, save_all=True, append_images=frames[1:], duration=400, loop=0, optimize=True)
    print(f"{args.out}: {len(frames)} of {len(pictures)} pictures (pause: {paused.answered} answered, "
          f"{paused.accepted} accepted; take-over: {took.takeovers} take-overs)")


def main() -> None:
    from qdp.files import ROOT

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="lunarlander")
    parser.add_argument("--steps", type=int, default=1500, help="demo: env steps of each pace")
    parser.add_argument("--frames", type=int, default=24, help="demo: pictures in the GIF")
    parser.add_argument("--out", default=str(ROOT / "docs" / "human_demo.gif"))
    parser.add_argument("--minutes", type=float, default=0.0, help="a session of this many minutes instead")
    parser.add_argument("--pace", default="pause", choices=("pause", "takeover"))
    parser.add_argument("--delay", type=float, default=1.0, help="session: the scripted person's seconds to answer")
    parser.add_argument("--window", action="store_true", help="open the window on $DISPLAY (else a dummy driver)")
    parser.add_argument("--shots", help="session: where the pictures go (default: FOLDER/shots)")
    parser.add_argument("--folder", help="session: the run's folder (default: a new temporary one)")
    parser.add_argument("--replay", action="store_true", help="session: then replay its log and compare, bit for bit")
    args = parser.parse_args()
    if not args.window:
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from qdp.tasks import get_card

    card = get_card(args.task)
    session(args, card) if args.minutes else demo(args, card)


if __name__ == "__main__":
    main()
