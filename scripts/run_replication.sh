#!/usr/bin/env bash
# The replication study (config/replication.yaml, docs/replication.md) from a pinned commit, task by task.
#
# Usage: scripts/run_replication.sh WORKTREE [TASK ...]        (from main's checkout; tasks default: all four)
#   once:  git worktree add --detach ../replication <commit>     (the commit the study runs; never moved)
#
# Runs each task's training cells in WORKTREE with WORKTREE's code on main's installed packages (a small
# WORKTREE/.venv whose .pth puts WORKTREE before main's site-packages, without main's editable qdp; so
# every run's config.json records the pinned commit), qdp-hrl first (phrl-matched needs it).
# When a task's cells are all done, their episodes.csv, evals.csv, config.json and the matched-advice
# record are copied into this checkout's results/replication/ and committed (only those paths), so a
# later session on a fresh machine keeps them. Stopped and started again, it skips what is committed
# and resumes running cells from their checkpoints (same machine) or restarts them (fresh machine).
set -euo pipefail

main=$(git rev-parse --show-toplevel)
worktree=$(cd "${1:?usage: scripts/run_replication.sh WORKTREE [TASK ...]}" && pwd)
shift
tasks=("$@")
[ ${#tasks[@]} -gt 0 ] || tasks=(pendulum lunarlander bipedal_hardcore walker2d)
commit=$(git -C "$worktree" rev-parse HEAD)
if [ -n "$(git -C "$worktree" status --porcelain --untracked-files=no)" ]; then
    echo "run_replication: $worktree has uncommitted changes; the study runs a pinned commit only" >&2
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

profile=replication
config=config/replication.yaml
cd "$worktree"
python -c "import qdp, sys; sys.exit(0 if qdp.__file__.startswith('$worktree/') else 1)" || {
    echo "run_replication: $worktree/.venv does not take qdp from $worktree" >&2; exit 1; }
snakemake --unlock --configfile "$config" >/dev/null 2>&1 || true

cells() {  # every per-seed episodes.csv of a task, optionally of one method
    python - "$1" "${2:-}" <<'EOF'
import sys, yaml
from qdp.study_config import StudyConfig
study = StudyConfig.from_dict(yaml.safe_load(open("config/replication.yaml")))
task, only = sys.argv[1], sys.argv[2]
for method in study.methods:
    if not only or method == only:
        for seed in study.seeds_of(task):
            print(f"results/{study.profile}/{task}/{method}/seed{seed}/episodes.csv")
EOF
}

commit_task() {  # copy a finished task's logs into main and commit only them
    local task=$1 files=() f
    while read -r f; do
        for name in episodes.csv evals.csv config.json; do
            files+=("$(dirname "$f")/$name")
        done
    done < <(cells "$task")
    for f in results/$profile/$task/*/config.json results/$profile/$task/*/matched_advice.*; do
        [ -e "$f" ] && files+=("$f")
    done
    for f in "${files[@]}"; do
        mkdir -p "$main/$(dirname "$f")"
        cp -p "$f" "$main/$f"
    done
    for attempt in 1 2 3 4 5 6; do  # main may be busy with another git command for a moment
        if git -C "$main" add -f -- "${files[@]}" &&
           git -C "$main" commit -q -m "replication: $task runs (${#files[@]} files, trained at $commit)" -- "${files[@]}"; then
            echo "run_replication: committed $task (${#files[@]} files)"
            return 0
        fi
        sleep 10
    done
    echo "run_replication: could not commit $task; its files are copied into $main/results/$profile/$task" >&2
    return 1
}

for task in "${tasks[@]}"; do
    mapfile -t targets < <(cells "$task")
    if (cd "$main" && git ls-files --error-unmatch "${targets[@]}" >/dev/null 2>&1); then
        echo "run_replication: $task already committed; skipped"
        continue
    fi
    mapfile -t first < <(cells "$task" qdp-hrl)
    echo "run_replication: $task: ${#targets[@]} cells from $commit ($(date -u +%H:%M))"
    snakemake -j2 --configfile "$config" --prioritize "${first[@]}" --rerun-triggers mtime -- "${targets[@]}"
    commit_task "$task"
done
echo "run_replication: done ($(date -u +%H:%M))"
