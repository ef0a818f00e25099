#!/usr/bin/env bash
# Stop a study that scripts/run_replication.sh runs in WORKTREE, so that a fresh machine can resume it: the runner
# stops (it starts nothing more), each trainer gets SIGTERM (it writes a checkpoint and exits), and each seed group's
# work folder at MIN_STEPS env steps or more (default 50000) is packed (`qdp pack`: B's actions, not its
# observations; ~20 MB for a Walker2d seed near its end) into main's results/<study>/<task>/<method>/.partial-s<seeds>.travel
# and committed (only those files). run_replication.sh unpacks them where the worktree lacks its own checkpoint, and
# each cell's commit removes its packed file again.
#
# Usage: scripts/stop_replication.sh WORKTREE      (from main's checkout; STUDY=NAME as for run_replication.sh)
set -euo pipefail

main=$(git rev-parse --show-toplevel)
worktree=$(cd "${1:?usage: scripts/stop_replication.sh WORKTREE}" && pwd)
min_steps=${MIN_STEPS:-50000}
config=$worktree/config/${STUDY:-replication}.yaml
[ -f "$config" ] || { echo "stop_replication: $worktree has no config/${STUDY:-replication}.yaml" >&2; exit 1; }
profile=$(python3 -c 'import sys, yaml; d = yaml.safe_load(open(sys.argv[1])); print(d.get("name") or d["profile"])' "$config")

in_worktree() {  # the pids of processes matching $1 whose working folder is the worktree
    local pid
    for pid in $(pgrep -f "$1" || true); do
        [ "$(readlink "/proc/$pid/cwd" 2>/dev/null)" = "$worktree" ] && echo "$pid"
    done
    return 0
}

runners=$(in_worktree 'scripts/run_replication.sh')
[ -n "$runners" ] && kill $runners 2>/dev/null || true  # first: it must not commit or start anything meanwhile
trainers=$(in_worktree 'python.* train ')
echo "stop_replication: runner ${runners:-none}, trainers ${trainers:-none} ($(date -u +%H:%M:%S))"
[ -n "$trainers" ] && kill -TERM $trainers 2>/dev/null || true
for _ in $(seq 300); do  # a trainer finishes its step and writes its checkpoint (seconds; a big one up to a minute)
    alive=$(for pid in $trainers; do kill -0 "$pid" 2>/dev/null && echo "$pid"; done || true)
    [ -z "$alive" ] && break
    sleep 1
done
[ -z "${alive:-}" ] || { echo "stop_replication: trainers $alive still run after 5 minutes; nothing packed" >&2; exit 1; }
for _ in $(seq 60); do  # snakemake sees its jobs fail and exits (it starts no job after a failure)
    [ -z "$(in_worktree 'snakemake')" ] && break
    sleep 1
done
late=$(in_worktree 'python.* train ')
[ -z "$late" ] || { echo "stop_replication: trainers $late started meanwhile; run this again" >&2; exit 1; }

packed=()
cd "$worktree"
for state in results/"$profile"/*/*/.partial-s*/state.pt; do
    [ -e "$state" ] || continue
    work=$(dirname "$state")
    [[ $(basename "$work") =~ ^\.partial-s[0-9]+(-[0-9]+)*$ ]] || continue  # (not a moved-aside .older copy)
    step=$(tail -qn1 "$work"/seed*/episodes.csv 2>/dev/null | cut -d, -f2 | grep -E '^[0-9]+$' | sort -n | head -1)
    if [ "${step:-0}" -lt "$min_steps" ]; then
        echo "stop_replication: $work is at step ${step:-0} (< MIN_STEPS $min_steps): not packed"
        continue
    fi
    mkdir -p "$main/$(dirname "$work")"
    "$main/.venv/bin/qdp" pack "$work" --to "$main/$work.travel"
    packed+=("$work.travel")
done
if [ ${#packed[@]} -gt 0 ]; then
    git -C "$main" add -f -- "${packed[@]}"
    git -C "$main" commit -q -m "$profile: packed partials to resume on another machine (${#packed[@]}: $(for f in "${packed[@]}"; do f=${f#results/$profile/}; echo "${f%.travel}"; done | paste -sd' '))" -- "${packed[@]}"
    echo "stop_replication: committed ${packed[*]}"
fi
