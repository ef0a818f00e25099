"""The demo recording of a person advising (issue 17): a scripted person (the shipped expert behind a virtual
gamepad, tests/scripted_person.py) answers QDP-HRL's prompts on LunarLander in pygame's window (the dummy
video driver: no display needed); the window at each prompt is saved and a sample of them becomes a GIF.

Usage: python scripts/human_demo.py [--task lunarlander] [--steps 1500] [--frames 16] [--out docs/human_demo.gif]
"""

import argparse
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))  # the scripted person: a test stand-in

from PIL import Image  # noqa: E402

from qdp.config import make_config  # noqa: E402
from qdp.engine.policy_io import load_policy  # noqa: E402
from qdp.engine.train import Trainer  # noqa: E402
from qdp.files import ROOT  # noqa: E402
from qdp.tasks import env_dims, get_card  # noqa: E402
from scripted_person import ScriptedPerson  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="lunarlander")
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--frames", type=int, default=16)
    parser.add_argument("--out", default=str(ROOT / "docs" / "human_demo.gif"))
    args = parser.parse_args()
    card = get_card(args.task)
    config = make_config({"task": args.task, "method": "qdp-hrl", "seeds": (0,), "total_steps": args.steps,
                          "eval_every": 0, "eval_episodes": 1, "td3.compile": False, "td3.hidden_dtype": "float32",
                          "advice.advisor": "human"})
    with tempfile.TemporaryDirectory() as tmp:
        trainer = Trainer(config, card, Path(tmp) / "run")
        trainer.advice.advisor.record = Path(tmp)
        person = ScriptedPerson(trainer, load_policy(ROOT / "experts" / args.task / "expert.pt", args.task,
                                                     *env_dims(card)), delay=0.05)
        person.train()
        shots = sorted(Path(tmp).glob("prompt*.png"))
        if not shots:
            raise SystemExit("no prompt in this run: nothing to record")
        count = min(args.frames, len(shots))
        pick = [shots[round(i * (len(shots) - 1) / max(count - 1, 1))] for i in range(count)]
        frames = [Image.open(p).convert("RGB") for p in pick]
        frames = [f.resize((f.width // 2, f.height // 2)) for f in frames]
        frames[0].save(args.out, save_all=True, append_images=frames[1:], duration=500, loop=0, optimize=True)
    print(f"{args.out}: {len(frames)} of {len(shots)} prompts ({person.answered} answered by the scripted person)")


if __name__ == "__main__":
    main()
