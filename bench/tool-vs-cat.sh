#!/usr/bin/env bash
# The command line's speed on a large mesh beside cat's (issue 24's goal:
# encode and decode each within 3x of reading and writing the file with cat),
# on one core (taskset -c 0), best of ROUNDS runs, files in the page cache.
# Every normpack output is fsync'd before its rename (atomic, durable
# outputs): the table gives cat with and without a sync of its output too.
#   bench/tool-vs-cat.sh [BUILD=build] [VERTICES=5000000] [ROUNDS=3] [DIR=a temporary folder]
set -euo pipefail
build=${1:-build} vertices=${2:-5000000} rounds=${3:-3}
dir=${4:-$(mktemp -d)}
np="$build/cli/normpack"
mesh="$dir/big.ply"
[ -f "$mesh" ] || "$build/bench/make_big_mesh" "$vertices" "$mesh"
"$build/bench/make_big_mesh" 16 "$dir/warm.ply" 2>/dev/null
raw="$dir/big.f32"
"$np" decode "$("$np" encode "$mesh" -o "$dir/raw-src.npk" --bits 16 -q --force && echo "$dir/raw-src.npk")" \
  -o "$raw" -q --force

best() {  # best wall time of the command over the rounds, in seconds
  local b=""
  for _ in $(seq "$rounds"); do
    local t0 t1
    t0=$(date +%s.%N)
    taskset -c 0 bash -c "$1" >/dev/null
    t1=$(date +%s.%N)
    b=$(echo "$t0 $t1 ${b:-1e9}" | awk '{d = $2 - $1; print (d < $3 ? d : $3)}')
  done
  echo "$b"
}

cat "$mesh" "$raw" >/dev/null  # into the page cache
size=$(stat -c %s "$mesh")
c=$(best "cat '$mesh' > '$dir/cat.out'")
cs=$(best "cat '$mesh' > '$dir/cat.out' && sync '$dir/cat.out'")
e=$(best "'$np' encode '$mesh' -o '$dir/big.npk' --bits 16 -q --force")
d=$(best "'$np' decode '$dir/big.npk' -o '$dir/back.ply' -q --force")
rc=$(best "cat '$raw' > '$dir/cat.out'")
re=$(best "'$np' encode '$raw' -o '$dir/raw.npk' --bits 16 -q --force")
rd=$(best "'$np' decode '$dir/raw.npk' -o '$dir/raw-back.f32' -q --force")
printf 'machine: %s, %s cores; one core used (taskset -c 0); best of %s\n' \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(nproc)" "$rounds"
printf '%-44s %8s %8s\n' "" "seconds" "x cat"
printf '%-44s %8.3f %8s\n' "cat mesh (${size} bytes) > file" "$c" "1.00"
printf '%-44s %8.3f %8.2f\n' "cat mesh > file && sync file" "$cs" "$(echo "$cs $c" | awk '{print $1 / $2}')"
printf '%-44s %8.3f %8.2f\n' "normpack encode mesh -> .npk (16 bits)" "$e" "$(echo "$e $c" | awk '{print $1 / $2}')"
printf '%-44s %8.3f %8.2f\n' "normpack decode .npk -> mesh .ply" "$d" "$(echo "$d $c" | awk '{print $1 / $2}')"
printf '%-44s %8.3f %8s\n' "cat raw normals ($(stat -c %s "$raw") bytes) > file" "$rc" "1.00"
printf '%-44s %8.3f %8.2f\n' "normpack encode .f32 -> .npk" "$re" "$(echo "$re $rc" | awk '{print $1 / $2}')"
printf '%-44s %8.3f %8.2f\n' "normpack decode .npk -> .f32" "$rd" "$(echo "$rd $rc" | awk '{print $1 / $2}')"
