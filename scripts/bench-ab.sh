#!/usr/bin/env bash
# Before/after speed of one benchmark, two builds of bench/normpack_bench run
# alternately (the machines here are shared and noisy, so interleaving is
# what makes the two comparable). Prints each binary's best and mean
# M items/s over the rounds.
#   scripts/bench-ab.sh FILTER BEFORE_BINARY AFTER_BINARY [ROUNDS=6]
# e.g. scripts/bench-ab.sh 'BM_Encode/barycentric_covering34_24/1/' /tmp/old/normpack_bench build/bench/normpack_bench
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,7p' "$0" >&2
  exit 1
fi
filter=$1 before=$2 after=$3 rounds=${4:-6}
for _ in $(seq "$rounds"); do
  for bin in "$before" "$after"; do
    # items_per_second in M/s, whichever prefix Google Benchmark chose (k, M, G)
    rate=$("$bin" --benchmark_min_time=0.3 --benchmark_filter="$filter" 2>&1 |
           grep -o 'items_per_second=[0-9.]*[kMG]' | head -1 |
           awk -F= '{v = $2 + 0; u = substr($2, length($2)); print (u == "G" ? v * 1000 : u == "k" ? v / 1000 : v)}' || true)
    [ -n "$rate" ] || { echo "$bin: no benchmark matches $filter" >&2; exit 1; }
    echo "$bin $rate"
  done
done | awk '{sum[$1] += $2; n[$1]++; if ($2 > best[$1]) best[$1] = $2}
            END {for (b in sum) printf "%s: best %.1f, mean %.1f M/s over %d runs\n", b, best[b], sum[b] / n[b], n[b]}'
