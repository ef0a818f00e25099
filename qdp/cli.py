"""The `qdp` command line: train, pretrain, evaluate, export, tasks, keys, status, cost (and bench).

Bad input (unknown task, method or config key, wrong type, missing or corrupt expert) ends with one
line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from qdp.aliases import ALIASES, RENAMED
from qdp.config import flat_keys, make_config
from qdp.errors import ConfigError
from qdp.exports import FORMATS
from qdp.overrides import parse_sets
from qdp.runfiles import CHECKPOINT_EVERY, RECORD_EVAL_SEED

EPILOG = "Config keys for --set: run `qdp keys`. Task cards: `qdp tasks`."


def _overrides(args, **extra) -> dict:
    sets = parse_sets(args.set or [])
    base = {"task": args.task, "seeds": tuple(args.seeds), "total_steps": args.total_steps, **extra}
    if args.device:
        base["device"] = args.device
    for key, flag in (("task", "--task"), ("method", "--method"), ("seeds", "--seeds"),
                      ("total_steps", "--total-steps"), ("device", "--device")):
        if key in sets:
            raise ConfigError(f"--set {key}=... conflicts with {flag}; give it as {flag} only")
    if getattr(args, "checkpoint_every", 1) <= 0:
        raise ConfigError(f"--checkpoint-every must be > 0, got {args.checkpoint_every}")
    _check_out(Path(args.out))
    return {**base, **sets}


def _check_out(out: Path, flag: str = "--out") -> None:
    """`flag`'s folder must be one this process can write (or one it can create); --out must name its own."""
    import os

    if flag == "--out" and (not str(out).strip() or out == Path(".")):
        raise ConfigError("--out is empty (or the working folder); name the run's own folder")
    existing = next((p for p in (out, *out.parents) if p.exists()), None)
    if existing is not None and not existing.is_dir():
        raise ConfigError(f"{flag} {out}: {existing} is a file, not a folder")
    if existing is not None and not os.access(existing, os.W_OK | os.X_OK):
        raise ConfigError(f"{flag} {out}: {existing} is not writable")


def cmd_train(args) -> int:
    from qdp.engine.rundir import AlreadyComplete, RunDir
    from qdp.engine.train import Trainer
    from qdp.tasks import get_card

    card = get_card(args.task)
    config = make_config(_overrides(args, method=args.method))
    if args.expert and config.advice.query_rule == "never":
        print(f"qdp: note: --expert is not used: method '{config.method}' asks no advice", file=sys.stderr)
    out = Path(args.out)
    if RunDir.completion_marker(out, config.seeds).exists() and not args.force:
        RunDir(out, config.seeds).check_completed(config, args.expert)
        print(f"{out} already holds a completed run; use --force to train it again", file=sys.stderr)
        return 0
    trainer = Trainer(config, card, out, expert=args.expert, checkpoint_every=args.checkpoint_every,
                      skip_if_complete=not args.force)
    try:
        trainer.run()
    except AlreadyComplete as done:  # by another process meanwhile, or an interrupted publish finished here
        print(f"{done}; use --force to train it again", file=sys.stderr)
        return 0
    finally:
        trainer.close()
    print(f"done: {out}")
    if config.advice.advisor in ("human", "replay"):  # what the person spent (replay: the recorded one)
        _print_cost(out)
    return 0


def _print_cost(out: Path) -> None:
    from qdp.study.cost import run_cost

    table = run_cost(out)
    print(table.drop(columns=[c for c in table if table[c].isna().all()]).to_string(index=False, float_format="%.3g"))


def cmd_cost(args) -> int:
    _print_cost(Path(args.out))
    return 0


def _sub(card) -> str:
    if card.subexpert_level is None:
        return f"{card.subexpert_target:g}"
    return f"{card.subexpert_level:g} of the way from random to expert"


def cmd_pretrain(args) -> int:
    from qdp.engine.pretrain import pretrain
    from qdp.tasks import get_card

    card = get_card(args.task)
    config = make_config(_overrides(args, method="td3"))
    if args.eval_episodes < 1:
        raise ConfigError(f"--eval-episodes must be >= 1 (the record's evaluation), got {args.eval_episodes}")
    record = pretrain(config, card, Path(args.out), eval_episodes=args.eval_episodes,
                      checkpoint_every=args.checkpoint_every, finalize=args.finalize)
    for name in ("expert", "subexpert"):
        r = record[name]
        reached = "reached" if r["target_reached"] else "NOT reached (best checkpoint kept)"
        print(f"{name}: target {r['target']} {reached} at step {r['step']} (seed {r['seed']}); "
              f"eval {r['eval_mean']:.1f} ± {r['eval_std']:.1f} over {record['evaluation']['episodes']} episodes")
    rnd = record["random"]
    print(f"random policy: eval {rnd['eval_mean']:.1f} ± {rnd['eval_std']:.1f} over {rnd['episodes']} episodes")
    for role, found in record["problems"].items():
        for problem in found:
            print(f"qdp: warning: {role}: {problem}; `qdp train` and the study refuse to advise with it unless "
                  "advice.expert_check is false", file=sys.stderr)
    return 0


def cmd_evaluate(args) -> int:
    from qdp.api import evaluate
    from qdp.tasks import get_card

    get_card(args.task)
    if args.episodes <= 0:
        raise ConfigError(f"--episodes must be > 0, got {args.episodes}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be >= 0 (a reset seed), got {args.seed}")
    if args.json and Path(args.json).is_dir():
        raise ConfigError(f"--json {args.json} is a folder; give a file name")
    if args.json:
        _check_out(Path(args.json).resolve().parent, flag="--json's folder")
    summary = evaluate(args.policy, args.task, args.episodes, args.seed)
    print(f"{summary['task']}: {summary['mean']:.2f} ± {summary['std']:.2f} (raw return, {args.episodes} episodes, "
          f"reset seeds {args.seed}..{args.seed + args.episodes - 1})")
    if args.json:
        from qdp.files import write_json

        write_json(Path(args.json), summary)
    return 0


def cmd_export(args) -> int:
    from qdp.api import export

    print(f"wrote {export(args.folder, args.out, args.format, args.entity, args.project)}")
    return 0


def cmd_tasks(args) -> int:
    from qdp.tasks import get_card, known_tasks

    for task in known_tasks():
        c = get_card(task)
        print(f"{c.id:18s} {c.make:18s} max {c.max_episode_steps:5d}  success > {c.success_threshold:g}  "
              f"I_R {c.return_gate:g}  experts {c.expert_target:g}/{_sub(c)}")
    return 0


def _defaults() -> dict[str, tuple[object, str]]:
    """Every built-in key -> (its default, its docstring)."""
    from qdp.config import RunConfig, field_docs

    documentation = field_docs(RunConfig)
    defaults = make_config()
    out = {}
    for key in flat_keys():
        value = defaults
        for part in key.split("."):
            value = getattr(value, part)
        out[key] = (value, documentation.get(key, ""))
    return out


def keys_markdown() -> str:
    """The built-in keys and parts as Markdown tables (docs/configuration.md's reference; installed plugins left out,
    so the page does not depend on what is installed)."""
    from qdp import plugins

    def cell(text) -> str:
        return " ".join(str(text).split()).replace("|", "\\|")

    lines = ["| key | default | meaning |", "|---|---|---|"]
    lines += [f"| `{key}` | `{value!s}` | {cell(doc)} |" for key, (value, doc) in _defaults().items()]
    lines += [f"| `{alias}` | | {_alias_words(alias, key)} |" for alias, key in ALIASES.items()]
    for kind, title in (("method", "Methods"), ("rule", "Query rules (`advice.query_rule`)"),
                        ("advisor", "Advisors (`advice.advisor`)")):
        lines += ["", f"{title}:", "", "| name | what |", "|---|---|"]
        lines += [f"| `{name}` | {cell(_part_line(part))} |" for name, part in plugins.parts(kind).items()
                  if part.origin == "qdp"]
    return "\n".join(lines) + "\n"


def _alias_words(alias: str, key: str) -> str:
    if alias in RENAMED:
        return f"the old name of `{key}`: accepted, and a record or checkpoint that uses it reads as `{key}`"
    return f"another name for `{key}`"


def cmd_keys(args) -> int:
    if args.markdown:
        print(keys_markdown(), end="")
        return 0
    for key, (value, doc) in _defaults().items():
        print(f"{key:30s} {value!s:12s} {doc}")
    for alias, key in ALIASES.items():
        print(f"{alias:30s} {'':12s} {_alias_words(alias, key)}")
    from qdp import plugins

    for key, setting in plugins.setting_keys().items():
        print(f"{key:30s} {setting.default!s:12s} {setting.doc}")
    for kind, title in (("method", "methods"), ("rule", "query rules (advice.query_rule)"),
                        ("advisor", "advisors (advice.advisor)")):
        print(f"\n{title}:")
        for name, part in plugins.parts(kind).items():
            where = "" if part.origin == "qdp" else f"  [{part.origin}]"
            print(f"  {name:28s} {_part_line(part)}{where}")
    return 0


def _part_line(part) -> str:
    """One line about a registered part: a method's delta, a rule's or advisor's first doc line."""
    if part.kind == "method":
        return ", ".join(f"{k}={v}" for k, v in part.target.items())
    from qdp.plugins import first_sentence

    return part.doc or first_sentence(part.load().__doc__)


def cmd_status(args) -> int:
    from qdp.study.status import main as status_main

    if args.jobs is not None and args.jobs < 1:
        raise ConfigError(f"-j must be >= 1 (jobs at a time), got {args.jobs}")
    return status_main(args.configfile, args.jobs)


def cmd_pack(args) -> int:
    from qdp.engine.travel import SUFFIX, pack

    work = Path(args.folder)
    dest = Path(args.to) if args.to else work.with_name(work.name + SUFFIX)
    info = pack(work, dest)
    print(f"packed {work} (step {info['step']:,}, checkpoint {info['checkpoint_bytes'] / 1e6:.1f} MB) into {dest} "
          f"({info['bytes'] / 1e6:.1f} MB); `qdp unpack {dest}` brings it back")
    return 0


def cmd_unpack(args) -> int:
    from qdp.engine.travel import SUFFIX, unpack

    src = Path(args.file)
    if not args.to and not src.name.endswith(SUFFIX):
        raise ConfigError(f"{src} does not end in {SUFFIX}: say where the work folder goes with --to")
    work = Path(args.to) if args.to else src.with_name(src.name[:-len(SUFFIX)])
    shown = {"next": 0.0}

    def progress(k: int, step: int) -> None:  # a line every ~10% of a seed's steps
        if step >= shown["next"]:
            print(f"  replaying the episodes of seed index {k}: step {step:,}", file=sys.stderr, flush=True)
            shown["next"] = step + 100_000

    info = unpack(src, work, progress=progress)
    print(f"unpacked {src} into {work}: seeds {', '.join(map(str, info['seeds']))} at step {info['step']:,}, every "
          f"episode replayed and checked ({info['seconds']:.0f} s); the run's own `qdp train` command resumes it")
    if info["packed_on"] != info["unpacked_on"]:
        print(f"qdp: note: packed on {info['packed_on']}, resumed here on {info['unpacked_on']}: its steps from "
              f"{info['step']:,} on train with this CPU's kernels (config.json's `moves` records it)", file=sys.stderr)
    return 0


def cmd_bench(args) -> int:
    from qdp.bench.command import main as bench_main
    from qdp.plugins import methods
    from qdp.validation import check_device

    if any(e < 1 for e in args.seeds):
        raise ConfigError(f"--seeds are the seed counts E of the rows and must be >= 1, got {args.seeds}")
    if args.threads is not None and args.threads < 1:
        raise ConfigError(f"--threads must be >= 1, got {args.threads}")
    unknown = [m for m in args.method if m not in methods()]
    if unknown:
        raise ConfigError(f"unknown method '{unknown[0]}' in --method; known methods: {', '.join(methods())}")
    if args.whole_process and args.method != ["td3"]:
        raise ConfigError("--whole-process times TD3 only (it compares with SB3's TD3); drop --method")
    if args.whole_process and args.steps < 1:
        raise ConfigError(f"--steps must be >= 1 (env steps per seed of each whole run), got {args.steps}")
    if getattr(args, "json", None) and Path(args.json).is_dir():
        raise ConfigError(f"--json {args.json} is a folder; give a file name")
    if getattr(args, "device", "cpu") != "cpu":
        check_device(args.device)
    import importlib.util

    if importlib.util.find_spec("stable_baselines3") is None:
        raise ConfigError("qdp bench compares with Stable-Baselines3's TD3, which is not installed: "
                          "pip install -c constraints.txt -e '.[bench]'")
    return bench_main(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="qdp", description="QDP-HRL replication harness (Luo et al., TNNLS 2024).",
                                     epilog=EPILOG)
    sub = parser.add_subparsers(dest="command", required=True)

    def run_args(p, method: bool):
        p.add_argument("--task", required=True, help="task card id (see `qdp tasks`)")
        if method:
            p.add_argument("--method", required=True, help="a registered method (td3, phrl, qdp-hrl, ...: `qdp keys`)")
        p.add_argument("--seeds", type=int, nargs="+", default=[0], help="seeds trained together, batched")
        p.add_argument("--total-steps", type=int, required=True, help="env steps per seed")
        p.add_argument("--out", required=True, help="output folder")
        p.add_argument("--device", default=None, help="torch device (default cpu)")
        p.add_argument("--set", nargs="*", action="extend", metavar="KEY=VALUE",
                       help="config overrides, e.g. advice.queue_prefill=10 (see `qdp keys`)")
        p.add_argument("--checkpoint-every", type=int, default=CHECKPOINT_EVERY, help="env steps between checkpoints")

    p = sub.add_parser("train", help="train one method on one task over seeds", epilog=EPILOG)
    run_args(p, method=True)
    p.add_argument("--expert", default=None, help="advisor policy file (default experts/<task>/expert.pt, "
                                                  "subexpert.pt for qdp-subhrl)")
    p.add_argument("--force", action="store_true", help="train again even if --out holds a completed run")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("pretrain", help="pretrain the expert and sub-optimal expert of a task", epilog=EPILOG)
    run_args(p, method=False)
    p.add_argument("--eval-episodes", type=int, default=20, help="episodes of the record's evaluation")
    p.add_argument("--finalize", action="store_true",
                   help="train nothing: write the experts found so far by an unfinished (checkpointed) run")
    p.set_defaults(func=cmd_pretrain)

    p = sub.add_parser("evaluate", help="deterministic evaluation of a policy file")
    p.add_argument("--task", required=True)
    p.add_argument("--policy", required=True, help="policy file (.pt)")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=RECORD_EVAL_SEED,
                   help="reset seed of the first episode (the record's default)")
    p.add_argument("--json", default=None, help="also write the result as JSON here")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("tasks", help="list the task cards")
    p.set_defaults(func=cmd_tasks)
    p = sub.add_parser("export", help="write runs for another library (rliable's score matrices, openrlbenchmark's "
                                      "offline dataset)")
    p.add_argument("folder", help="a run's --out, a method's folder or a study's results tree")
    p.add_argument("--format", default="rliable", choices=FORMATS)
    p.add_argument("--out", default=None, help="rliable: the file to write (.npz); openrlbenchmark: the dataset "
                                               "folder (default: openrlbenchmark's own, where its rlops reads)")
    p.add_argument("--entity", default="qdp", help="openrlbenchmark: the W&B entity the runs are filed under")
    p.add_argument("--project", default=None, help="openrlbenchmark: the project (default: the folder's name)")
    p.set_defaults(func=cmd_export)
    p = sub.add_parser("keys", help="list every config key with its default and meaning")
    p.add_argument("--markdown", action="store_true",
                   help="the built-in keys and parts as Markdown tables (docs/configuration.md's reference)")
    p.set_defaults(func=cmd_keys)

    p = sub.add_parser("status", help="how far a study is: each training job's step, steps/s and the time left")
    p.add_argument("configfile", nargs="?", default="config/config.yaml",
                   help="the study's config, as given to snakemake --configfile (default config/config.yaml)")
    p.add_argument("-j", "--jobs", type=int, default=2, help="jobs at a time, as snakemake -j (default 2)")
    p.set_defaults(func=cmd_status)

    p = sub.add_parser("cost", help="what advice cost the advisor in a finished run: prompts, answers, latency, "
                                    "minutes asked to watch")
    p.add_argument("out", help="the run's --out folder")
    p.set_defaults(func=cmd_cost)

    p = sub.add_parser("pack", help="a stopped run's work folder as one small file for another machine (B's "
                                    "actions, not its observations)")
    p.add_argument("folder", help="the work folder (<out>/.partial-s<seeds>) of a stopped run")
    p.add_argument("--to", default=None, help="the file to write (default: the folder's name + .travel beside it)")
    p.set_defaults(func=cmd_pack)
    p = sub.add_parser("unpack", help="a packed work folder back, its episodes replayed and checked; `qdp train` "
                                      "then resumes it")
    p.add_argument("file", help="a file written by `qdp pack`")
    p.add_argument("--to", default=None, help="the work folder to write (default: the file's name without .travel); "
                                              "it must not exist or be empty")
    p.set_defaults(func=cmd_unpack)

    p = sub.add_parser("bench", help="steps/s of this engine vs Stable-Baselines3 TD3")
    p.add_argument("--task", default="walker2d")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 4, 8], help="E values to time")
    p.add_argument("--quick", action="store_true", help="fewer steps and repeats (under 3 minutes)")
    p.add_argument("--whole-process", action="store_true",
                   help="time whole `qdp train` processes (compiling included) against whole SB3 runs")
    p.add_argument("--steps", type=int, default=20_000, help="with --whole-process: env steps per seed")
    p.add_argument("--eager", action="store_true", help="with --whole-process: also time the eager float32 path")
    p.add_argument("--method", nargs="+", default=["td3"],
                   help="methods of the engine rows (td3, phrl, qdp-hrl, qdp-subhrl; default td3; SB3 is always TD3)")
    p.add_argument("--threads", type=int, default=None,
                   help="threads of every row, engine and SB3 alike (default: all cores)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--json", default=None)
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from qdp.engine.health import NonFinite
    from qdp.engine.train import Interrupted

    try:
        return args.func(args)
    except ConfigError as err:
        print(f"qdp: error: {err}", file=sys.stderr)
        return 2
    except Interrupted as err:
        if err.closed:  # the person ended the session: not an error
            print(f"qdp: {err}; run the same command again to go on from there", file=sys.stderr)
            return 0
        print(f"qdp: {err}; run the same command again to resume", file=sys.stderr)
        return 130
    except NonFinite as err:
        print(f"qdp: non-finite value: {err}", file=sys.stderr)
        return 3
    except BrokenPipeError:  # `qdp status | head`: the reader left; not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as err:
        import errno

        if err.errno not in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT):
            raise
        # files are written through temporary names and renames: what was written before is intact
        print(f"qdp: error: could not write {err.filename or 'a file'}: {err.strerror} (disk full or a file-size "
              "limit); files written before, and the last checkpoint, are kept", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())


