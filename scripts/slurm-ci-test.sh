#!/usr/bin/env bash
# The cluster path for real: a one-node SLURM on this machine runs the ci profile through
# profiles/slurm; one training job is killed (kill -9) mid-run and Snakemake's retry re-submits it,
# which resumes from its checkpoint. Ends by checking the manifest. Output: logs/slurm_ci/test.log.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
bash scripts/slurm-local.sh
rm -rf results/slurm_ci reports/slurm_ci logs/slurm_ci .snakemake/slurm_logs
mkdir -p logs/slurm_ci
snakemake --profile profiles/slurm --configfile=config/ci.yaml \
  --config profile=slurm_ci experts_dir=results/slurm_ci/experts \
  --default-resources slurm_partition=debug runtime=30 mem_mb=2000 \
  --slurm-status-command squeue --slurm-no-account -- reports/all > logs/slurm_ci/snakemake.log 2>&1 &
smk=$!
victim="results/slurm_ci/lunarlander/qdp-hrl"
for _ in $(seq 600); do
  ls "$victim"/.partial*/state.pt >/dev/null 2>&1 && break
  sleep 1
done
pid=$(pgrep -f "python[^ ]* [^ ]*qdp train --task lunarlander --method qdp-hrl" | head -n 1 || true)
[ -n "$pid" ] || { echo "no running job to kill" >&2; kill "$smk"; exit 1; }
echo "killing pid $pid ($(tr '\0' ' ' < /proc/"$pid"/cmdline | cut -c1-120)) after its first checkpoint"
kill -9 "$pid"
wait "$smk"
grep -E "Error in rule|Trying to restart|resubmit|attempt" logs/slurm_ci/snakemake.log | head -n 5 || true
tail -n 3 logs/slurm_ci/snakemake.log
python -m qdp.study.manifest reports/all
grep -c . results/slurm_ci/lunarlander/qdp-hrl/seed0/episodes.csv
