#!/usr/bin/env bash
# Training throughput on this machine: one process with 2 LibTorch threads against two
# data-parallel ranks with 1 thread each (scripts/train_distributed.sh), both at the shipped
# configuration's global batch (configs/pidloc_cpu.yaml: 4 samples per step; 2 per rank when
# there are two). Prints the steady-state samples per second of each trial and the medians.
#
#   bench/train_throughput.sh BUILD DATA [SECONDS] [TRIALS]
#   bench/train_throughput.sh build OUT/merged 90 3
#
# DATA is a cross-view layout (scripts/cross_view_data.sh). Every trial trains from scratch on
# the first 200 frames of its training split, so that the in-memory frame cache is full after 50
# steps; the rate is taken from the log rows after step 60, so it leaves out the start-up and the
# first decoding of each frame. Run nothing else heavy meanwhile.
set -euo pipefail

build=${1:?usage: $0 BUILD DATA [SECONDS] [TRIALS]}
data=${2:?usage: $0 BUILD DATA [SECONDS] [TRIALS]}
seconds=${3:-90}
trials=${4:-3}
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc=$(cd "$build" && pwd)/bin/pidloc
work=$(mktemp -d /tmp/pidloc_throughput.XXXXXX)
# The first 200 training frames as a split of their own, beside the layout's others; removed
# with the work folder however the script ends.
split=throughput200
trap 'rm -rf "$work" "$data/${split}_files.txt"' EXIT
head -n 200 "$data/train_files.txt" > "$data/${split}_files.txt"

minutes=$(python3 -c "print($seconds / 60.0)")
config() {  # threads per_rank_batch -> a copy of the shipped configuration
  sed -e "s/^  threads: .*/  threads: $1/" -e "s/^  batch_size: .*/  batch_size: $2/" \
      -e "s/^  max_minutes: .*/  max_minutes: $minutes/" -e "s/^  log_every: .*/  log_every: 5/" \
      -e "s/^  train_split: .*/  train_split: $split/" "$root/configs/pidloc_cpu.yaml"
}
grep -q "^  train_split:" "$root/configs/pidloc_cpu.yaml" || {
  echo "$0: configs/pidloc_cpu.yaml has no data.train_split key to point at the subset" >&2; exit 2; }

rate() {  # train_log.csv global_batch -> samples per second after step 60
  python3 - "$1" "$2" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if int(r["step"]) >= 60]
if len(rows) < 2: sys.exit("too few log rows after step 60: train longer")
a, b = rows[0], rows[-1]
print(f"{(int(b['step']) - int(a['step'])) * int(sys.argv[2]) / (float(b['elapsed_s']) - float(a['elapsed_s'])):.3f}")
EOF
}

config 2 4 > "$work/one.yaml"
config 1 2 > "$work/two.yaml"
declare -a one two
for ((t = 1; t <= trials; ++t)); do
  "$pidloc" train --config "$work/one.yaml" --data "$data" --out "$work/one_$t" > "$work/one_$t.log" 2>&1
  one+=("$(rate "$work/one_$t/train_log.csv" 4)")
  PIDLOC=$pidloc MASTER_PORT=$((29700 + t)) bash "$root/scripts/train_distributed.sh" 2 \
    "$work/two.yaml" --data "$data" --out "$work/two_$t" > "$work/two_$t.log" 2>&1
  two+=("$(rate "$work/two_$t/train_log.csv" 4)")
  echo "trial $t: 1 process x 2 threads ${one[-1]} samples/s, 2 processes x 1 thread ${two[-1]} samples/s"
done
python3 - "${one[*]}" "${two[*]}" <<'EOF'
import statistics, sys
one = [float(x) for x in sys.argv[1].split()]
two = [float(x) for x in sys.argv[2].split()]
m1, m2 = statistics.median(one), statistics.median(two)
print(f"median samples/s: 1 process x 2 threads {m1:.2f}, 2 processes x 1 thread {m2:.2f}; "
      f"ratio {m2 / m1:.2f}")
EOF
