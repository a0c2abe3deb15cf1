#!/usr/bin/env bash
# Data-parallel `pidloc train` on one machine: N ranks, each a process with the configuration's
# train.threads, started with the variables torchrun would set (RANK, WORLD_SIZE, LOCAL_RANK,
# MASTER_ADDR=127.0.0.1, MASTER_PORT). Rank 0 writes the checkpoints, the log and loss.png.
#
#   bash scripts/train_distributed.sh N CONFIG [pidloc train options...]
#   bash scripts/train_distributed.sh 2 configs/pidloc_cpu.yaml --data OUT/merged --out runs/dp
#
# Environment: PIDLOC (the program, default build/bin/pidloc), MASTER_PORT (default 29500).
# Exits with the first failing rank's status; a rank that fails makes the others stop within
# train.rank_timeout_s (see frontend/training/internal/data_parallel.h), and Ctrl-C stops them all.
set -euo pipefail

if [ $# -lt 2 ] || ! [[ "$1" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 N CONFIG [pidloc train options...]  (N: the number of ranks, >= 1)" >&2
  exit 2
fi
ranks=$1
config=$2
shift 2
pidloc=${PIDLOC:-build/bin/pidloc}
port=${MASTER_PORT:-29500}
[ -x "$pidloc" ] || { echo "$0: $pidloc is not an executable (build it, or set PIDLOC)" >&2; exit 2; }
[ -f "$config" ] || { echo "$0: $config: no such configuration" >&2; exit 2; }

pids=()
stop_all() { kill "${pids[@]}" 2>/dev/null || true; }
trap 'stop_all; exit 130' INT TERM
for ((rank = 0; rank < ranks; ++rank)); do
  RANK=$rank WORLD_SIZE=$ranks LOCAL_RANK=$rank MASTER_ADDR=127.0.0.1 MASTER_PORT=$port \
    "$pidloc" train --config "$config" "$@" &
  pids+=($!)
done

status=0
for ((rank = 0; rank < ranks; ++rank)); do
  code=0
  wait "${pids[$rank]}" || code=$?
  if [ $code -ne 0 ]; then
    echo "$0: rank $rank exited with status $code" >&2
    [ $status -ne 0 ] || status=$code
  fi
done
exit $status
