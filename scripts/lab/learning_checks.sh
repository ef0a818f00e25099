#!/usr/bin/env bash
# The fast path's learning checks (docs/performance.md, "Fast path vs eager float32"): for each task,
# TD3 and QDP-HRL, seeds 0 1 2, STEPS env steps, once on the eager float32 path and once on the fast
# path (td3.compile + bfloat16 hidden products), two jobs at a time with one thread each.
# Usage: bash scripts/lab/learning_checks.sh [ROOT=runs/learn-default] [STEPS=100000] [TASKS="lunarlander walker2d"]
# Then:  python scripts/lab/learning_check.py ROOT/<task>   (the table)
set -euo pipefail
# the rules call `qdp`: put the venv first on PATH when one is there
[ -d .venv/bin ] && export PATH="$PWD/.venv/bin:$PATH"
root=${1:-runs/learn-default}
steps=${2:-100000}
tasks=${3:-lunarlander walker2d}
declare -A path_sets=([eager]="td3.compile=false td3.hidden_dtype=float32"
                      [fast]="td3.compile=true td3.hidden_dtype=bfloat16")
jobs=()
for path in eager fast; do          # the slower path first, so the two workers finish together
  for task in $tasks; do
    for method in td3 qdp-hrl; do
      jobs+=("qdp train --task $task --method $method --seeds 0 1 2 --total-steps $steps \
--out $root/$task/$path/$method --set threads=1 eval_every=10000 eval_episodes=10 ${path_sets[$path]} \
> $root/logs/${task}_${path}_${method}.log 2>&1")
    done
  done
done
mkdir -p "$root/logs"
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c '{}'
