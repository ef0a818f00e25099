#!/usr/bin/env bash
# A study (config/replication.yaml by default, docs/replication.md; STUDY=zoo: config/zoo.yaml, docs/zoo.md) from a
# pinned commit, task by task.
#
# Usage: scripts/run_replication.sh WORKTREE [TASK ...]        (from main's checkout; tasks default: all four)
#   once:  git worktree add --detach ../replication <commit>     (the commit the study runs; never moved)
#   JOBS=N (default 2): training jobs at a time;  THREADS=N (default 1): torch threads of each training job (one job
#   on two threads finishes a seed in ~0.65x the time of one thread, beside nothing else: for a seed that must finish
#   within a fixed time; two one-thread jobs make more steps in all, docs/performance.md);  METHODS="a b": only these methods' cells (default: every method);
#   FIRST="a b" (default qdp-hrl): these methods' cells are scheduled first (e.g. one whose checkpoints wait here);
#   STUDY=NAME (default replication): the study of config/NAME.yaml, its cells under results/<its name>/;
#   PLAN_ONLY=1: restore the committed cells and packed partials into WORKTREE, say what would run, run nothing.
#   Stop it with scripts/stop_replication.sh WORKTREE (checkpoints packed into main, for a fresh machine).
#   Two tasks side by side, one job each, in two worktrees of the same commit:
#     JOBS=1 scripts/run_replication.sh ../replication bipedal_hardcore &
#     JOBS=1 METHODS=qdp-hrl scripts/run_replication.sh ../replication-2 walker2d &
#
# Runs each task's training cells in WORKTREE with WORKTREE's code on main's installed packages (a small
# WORKTREE/.venv whose .pth puts WORKTREE before main's site-packages, without main's editable qdp; so
# every run's config.json records the pinned commit), qdp-hrl first (phrl-matched needs it).
# As soon as a seed group's cells of a method are done (one training job), their episodes.csv, evals.csv,
# config.json, the method's config.json and its matched-advice record are copied into this checkout's
# results/<study>/ and committed (only those paths), so a later session on a fresh machine keeps them and a
# lost job costs at most one job's hours. Stopped and started again, it copies the committed cells back into the
# worktree (a fresh machine), skips them, and resumes running cells from their checkpoints (those run first): the
# worktree's own (same machine) or those that scripts/stop_replication.sh packed into main (`qdp pack`: B's actions,
# ~20 MB for a Walker2d seed near its end) and it unpacks here; a cell without either starts from step 0. Each cell's
# commit also removes its packed partial from main. A committed cell trained at another budget than the config's `steps` is not
# "done": it is neither restored nor skipped, and its new run replaces it.
set -euo pipefail

main=$(git rev-parse --show-toplevel)
worktree=$(cd "${1:?usage: scripts/run_replication.sh WORKTREE [TASK ...]}" && pwd)
shift
tasks=("$@")
[ ${#tasks[@]} -gt 0 ] || tasks=(pendulum lunarlander bipedal_hardcore walker2d)
commit=$(git -C "$worktree" rev-parse HEAD)
# (its results/ is the study's own output: a trainer rewrites a method's config.json there, and a rerun must start)
if [ -n "$(git -C "$worktree" status --porcelain --untracked-files=no -- . ':!results')" ]; then
    echo "run_replication: $worktree has uncommitted changes to its code; the study runs a pinned commit only" >&2
    exit 1
fi
if [ ! -x "$worktree/.venv/bin/qdp" ]; then  # main's packages, the worktree's qdp (no pip, no download)
    site=$("$main/.venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
    python3 -m venv --without-pip "$worktree/.venv"
    own=$("$worktree/.venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
    printf '%s\n%s\n' "$worktree" "$site" > "$own/qdp-worktree.pth"  # a .pth line's own .pth files are not read
    for tool in "qdp qdp.cli" "snakemake snakemake.cli"; do
        read -r name module <<< "$tool"
        printf '#!%s\nimport sys\nfrom %s import main\nsys.exit(main())\n' "$worktree/.venv/bin/python" "$module" \
            > "$worktree/.venv/bin/$name"
        chmod +x "$worktree/.venv/bin/$name"
    done
fi
export PATH="$worktree/.venv/bin:$PATH"

config=config/${STUDY:-replication}.yaml
cd "$worktree"
[ -f "$config" ] || { echo "run_replication: $worktree has no $config (STUDY=${STUDY:-replication})" >&2; exit 1; }
# the study's results folder: its `name` (`profile` in code pinned before issue 31's rename)
profile=$(python3 -c 'import sys, yaml; d = yaml.safe_load(open(sys.argv[1])); print(d.get("name") or d["profile"])' "$config")
python -c "import qdp, sys; sys.exit(0 if qdp.__file__.startswith('$worktree/') else 1)" || {
    echo "run_replication: $worktree/.venv does not take qdp from $worktree" >&2; exit 1; }
snakemake --unlock --configfile "$config" >/dev/null 2>&1 || true

cells() {  # every per-seed episodes.csv of a task, optionally of one method, one seed group a line
    python - "$1" "${2:-}" "$profile" "$config" <<'EOF'
import sys, yaml
try:
    from qdp.study.design import StudyConfig
except ImportError:  # the code of a study pinned before 2026-12-17 (issue 31 renamed the module)
    from qdp.study.config import StudyConfig
task, only, profile, config = sys.argv[1:5]
study = StudyConfig.from_dict(yaml.safe_load(open(config)))
for method in study.methods:
    if not only or method == only:
        for group in study.seed_groups(task):
            print(" ".join(f"results/{profile}/{task}/{method}/seed{seed}/episodes.csv" for seed in group))
EOF
}

stale() {  # of these committed cells (episodes.csv paths), those trained at another budget than the config's
    (cd "$main" && python - "$config" "$@" <<'EOF'
import json, sys, yaml
from pathlib import Path
try:
    from qdp.study.design import StudyConfig
except ImportError:  # the code of a study pinned before 2026-12-17 (issue 31 renamed the module)
    from qdp.study.config import StudyConfig
study = StudyConfig.from_dict(yaml.safe_load(open(sys.argv[1])))
for cell in sys.argv[2:]:
    record, task = Path(cell).with_name("config.json"), Path(cell).parts[2]
    if record.exists() and task in study.steps and json.load(open(record))["config"]["total_steps"] != study.steps[task]:
        print(cell)
EOF
    )
}

group_files() {  # the files a finished seed group leaves: per-seed logs and config, the method's config and matching record
    local cell name dir
    for cell in "$@"; do
        for name in episodes.csv evals.csv config.json; do
            echo "$(dirname "$cell")/$name"
        done
    done
    dir=$(dirname "$(dirname "$1")")
    for cell in "$dir/config.json" "$dir"/matched_advice.*; do
        [ -e "$cell" ] && echo "$cell"
    done
    return 0
}

committed() {  # are all these cells (episodes.csv paths) in main's history, trained at the config's budget?
    (cd "$main" && git ls-files --error-unmatch "$@" >/dev/null 2>&1) && [ -z "$(stale "$@")" ]
}

finished() {  # have all these cells been published in the worktree (episodes.csv comes last)?
    local f
    for f in "$@"; do [ -e "$f" ] || return 1; done
}

commit_group() {  # copy a finished seed group's logs into main and commit only them (and drop its packed partial)
    local files paths f label seeds travel
    mapfile -t files < <(group_files "$@")
    label=${1#results/$profile/}; label=${label%%/seed*}
    seeds=$(for f in "$@"; do basename "$(dirname "$f")"; done | paste -sd' ')
    for f in "${files[@]}"; do
        mkdir -p "$main/$(dirname "$f")"
        cp -p "$f" "$main/$f"
    done
    travel=$(dirname "$(dirname "$1")")/.partial-s$(for f in "$@"; do f=$(basename "$(dirname "$f")"); echo "${f#seed}"; done | paste -sd-).travel
    paths=("${files[@]}")
    if (cd "$main" && git ls-files --error-unmatch "$travel" >/dev/null 2>&1); then  # the packed partial it resumed:
        rm -f "$main/$travel"  # its removal goes in the same commit
        paths+=("$travel")
    fi
    for attempt in 1 2 3 4 5 6; do  # main may be busy with another git command for a moment
        if git -C "$main" add -f -- "${files[@]}" &&
           git -C "$main" commit -q -m "$profile: $label $seeds runs (${#files[@]} files, trained at $commit)" \
               -- "${paths[@]}"; then
            echo "run_replication: committed $label $seeds (${#files[@]} files, $(date -u +%H:%M))"
            return 0
        fi
        sleep 10
    done
    echo "run_replication: could not commit $label $seeds; its files are copied into $main/results/$profile" >&2
    return 1
}

declare -A settled=()    # seed groups known to be committed: checked once, not every minute (each check starts Python)
declare -A group_lines=()  # "task method" -> its seed groups (`cells`), read once
commit_finished() {  # commit every seed group of a task that has finished and is not committed yet
    local method group
    [ -n "${method_list:-}" ] || method_list=$(methods)
    for method in $method_list; do
        [ -n "${group_lines["$1 $method"]:-}" ] || group_lines["$1 $method"]=$(cells "$1" "$method")
        while read -r -a group; do
            [ ${#group[@]} -gt 0 ] && [ -z "${settled["${group[*]}"]:-}" ] || continue
            finished "${group[@]}" || continue
            if committed "${group[@]}" || commit_group "${group[@]}"; then
                settled["${group[*]}"]=1
            fi
        done <<< "${group_lines["$1 $method"]}"
    done
}

restore_committed() {  # a fresh machine: the task's committed cells back into the worktree, so the DAG keeps them
    local f old
    old=" $(stale $(cd "$main" && git ls-files "results/$profile/$1" | grep '/episodes.csv$') | paste -sd' ') "
    (cd "$main" && git ls-files "results/$profile/$1") | sort -t/ -k5 | while read -r f; do
        [[ $f == *.travel ]] && continue  # a packed partial: restore_travel's
        [[ $old == *" $(dirname "$f")/episodes.csv "* ]] && continue  # another budget's cell: it is run again
        if [ ! -e "$f" ]; then  # new mtimes (no -p): newer than the worktree's experts, matched_advice last
            mkdir -p "$(dirname "$f")"
            cp "$main/$f" "$f"
        fi
    done
    find "results/$profile/$1" -name 'matched_advice.*' -exec touch {} + 2>/dev/null || true
}

restore_travel() {  # a fresh machine: each partial that scripts/stop_replication.sh packed into main, unpacked (its
    local f work verdict  # episodes replayed and checked) into the worktree, unless the worktree's own is as far on
    (cd "$main" && git ls-files "results/$profile/$1" | grep '/\.partial-s[0-9-]*\.travel$' || true) | while read -r f; do
        work=${f%.travel}
        # (-I: main's qdp, which has qdp.engine.travel, not the worktree's in the current folder)
        verdict=$("$main/.venv/bin/python" -I - "$main/$f" "$work/state.pt" "$config" "$1" <<'EOF'
import sys
from pathlib import Path

import yaml

from qdp.engine import checkpoint, travel
from qdp.study.design import StudyConfig

packed, own, config, task = sys.argv[1:5]
head = travel.header(packed)
steps = StudyConfig.from_dict(yaml.safe_load(open(config))).steps_of(task)
if head["total_steps"] != steps:  # packed under another budget: its run is not this study's cell any more
    print(f"other-budget {head['total_steps']}")
elif Path(own).exists() and checkpoint.read_raw(Path(own))["step"] >= head["step"]:
    print("own")
else:
    print("unpack")
EOF
        ) || { echo "run_replication: $f could not be read (above); left as it is" >&2; continue; }
        case $verdict in
            own) continue ;;  # the same machine: its own checkpoint is as far on
            other-budget*) echo "run_replication: $f was packed at a budget of ${verdict#* } steps, the study's is" \
                                "another: not unpacked (its cell starts from step 0; the cell's commit removes the file)" >&2
                           continue ;;
        esac
        if [ -e "$work/state.pt" ]; then
            echo "run_replication: $f is further on than $work's own checkpoint; that one moves to $work.older"
            rm -rf "$work.older" && mv "$work" "$work.older"
        fi
        rm -rf "$work"  # (a start that wrote no checkpoint: nothing to keep)
        echo "run_replication: unpacking $f ($(date -u +%H:%M))"
        "$main/.venv/bin/qdp" unpack "$main/$f" --to "$work" ||
            echo "run_replication: $f did not unpack (above); that seed group starts from step 0" >&2
    done
}

methods() {  # the config's methods, or those of METHODS (each must be one of the config's)
    python - "$config" "${METHODS:-}" <<'EOF'
import sys, yaml
listed = yaml.safe_load(open(sys.argv[1]))["methods"]
wanted = sys.argv[2].split() or listed
unknown = [m for m in wanted if m not in listed]
if unknown:
    sys.exit(f"run_replication: METHODS names {unknown}, not among the study's methods {listed}")
print(" ".join(wanted))
EOF
}

run_cells() {  # TASK [snakemake options --] CELLS...: snakemake on these cells, committing each seed group once done
    local task=$1 smk
    shift
    [[ " $* " == *" -- "* ]] || set -- -- "$@"
    local threads=${THREADS:-1} rules
    [[ $threads =~ ^[1-9][0-9]*$ ]] || { echo "run_replication: THREADS must be a whole number >= 1, got '$threads'" >&2; exit 1; }
    mapfile -t rules < <(snakemake --list-rules --configfile "$config" 2>/dev/null | grep -E '^train_' | sed "s/\$/=$threads/")
    snakemake --cores $(( ${JOBS:-2} * threads )) --configfile "$config" --rerun-triggers mtime \
        ${rules:+--set-threads "${rules[@]}"} "$@" &
    smk=$!
    while kill -0 "$smk" 2>/dev/null; do  # commit each seed group as soon as its cells are done
        sleep 60
        commit_finished "$task"
    done
    wait "$smk" || { echo "run_replication: snakemake failed on $task" >&2; exit 1; }
    commit_finished "$task"
}

for task in "${tasks[@]}"; do
    mapfile -t all < <(cells "$task" | tr ' ' '\n')
    if committed "${all[@]}"; then
        echo "run_replication: $task already committed; skipped"
        continue
    fi
    restore_committed "$task"
    restore_travel "$task"
    targets=()
    wanted=$(methods)
    for method in $wanted; do
        while read -r -a group; do
            committed "${group[@]}" || targets+=("${group[@]}")
        done < <(cells "$task" "$method")
    done
    first=()  # QDP-HRL first where it is to run (phrl-matched waits for it), or FIRST's methods; --prioritize also adds
    for method in ${FIRST:-qdp-hrl}; do  # their files to the DAG
        if [[ " $(METHODS='' methods) " != *" $method "* ]]; then
            echo "run_replication: FIRST names '$method', not one of the study's methods: $(METHODS='' methods)" >&2
            exit 1
        fi
        [[ " $wanted " == *" $method "* ]] || continue
        for cell in "${targets[@]}"; do
            [[ $cell == */$method/* ]] && first+=("$cell")
        done
    done
    [ ${#first[@]} -gt 0 ] && first=(--prioritize "${first[@]}")
    echo "run_replication: $task: ${#targets[@]} cells to run from $commit ($(date -u +%H:%M))"
    if [ ${#targets[@]} -eq 0 ]; then  # (snakemake without targets would build the default target: the whole study)
        commit_finished "$task"
        continue
    fi
    # seed groups whose checkpoint waits here (same machine) are the call's prioritised cells (instead of FIRST's),
    # the furthest on first: they start first and finish (and are committed) first, and no core waits for them
    mapfile -t resumed < <(for method in $wanted; do
        while read -r -a group; do
            committed "${group[@]}" && continue
            seeds=$(for f in "${group[@]}"; do f=$(basename "$(dirname "$f")"); echo "${f#seed}"; done | paste -sd-)
            work=results/$profile/$task/$method/.partial-s$seeds
            [ -e "$work/state.pt" ] || continue
            step=$(tail -qn1 "$work"/seed*/episodes.csv 2>/dev/null | cut -d, -f2 | grep -E '^[0-9]+$' | sort -n | head -1)
            echo "${step:-0} ${group[*]}"
        done < <(cells "$task" "$method")
    done | sort -rn | cut -d' ' -f2-)
    if [ ${#resumed[@]} -gt 0 ]; then
        # shellcheck disable=SC2206  # (cell paths hold no spaces)
        left=(${resumed[@]})
        echo "run_replication: $task: from their checkpoints first: ${left[*]} ($(date -u +%H:%M))"
        first=(--prioritize "${left[@]}")
    fi
    if [ -n "${PLAN_ONLY:-}" ]; then
        echo "run_replication: PLAN_ONLY: would run ${targets[*]}${resumed:+ (${resumed[*]} from their checkpoints)}"
        continue
    fi
    run_cells "$task" "${first[@]}" -- "${targets[@]}"
done
echo "run_replication: done ($(date -u +%H:%M))"
