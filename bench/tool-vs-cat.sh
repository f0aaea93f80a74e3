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

# Best wall time and best CPU time (user + system) of the command over the
# rounds, in seconds: "WALL CPU". On a shared machine the CPU time is the
# steadier of the two.
best() {
  local bw=1e9 bc=1e9 w u s out
  for _ in $(seq "$rounds"); do
    out=$( { TIMEFORMAT='%R %U %S'; time taskset -c 0 bash -c "$1" >/dev/null 2>&1; } 2>&1 | tail -1)
    read -r w u s <<<"$out"
    bw=$(echo "$w $bw" | awk '{print ($1 < $2 ? $1 : $2)}')
    bc=$(echo "$u $s $bc" | awk '{c = $1 + $2; print (c < $3 ? c : $3)}')
  done
  echo "$bw $bc"
}

row() {  # LABEL "WALL CPU" of it, "WALL CPU" of its cat
  local w u cw cu
  read -r w u <<<"$2"
  read -r cw cu <<<"$3"
  printf '%-44s %8.3f %8.2f %8.3f %8.2f\n' "$1" "$w" "$(echo "$w $cw" | awk '{print $1 / $2}')" "$u" \
    "$(echo "$u $cu" | awk '{print ($2 > 0 ? $1 / $2 : 0)}')"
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
printf 'machine: %s, %s cores; one core used (taskset -c 0); best of %s; load average %s\n' \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(nproc)" "$rounds" "$(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-44s %8s %8s %8s %8s\n' "" "wall s" "x cat" "cpu s" "x cat"
row "cat mesh (${size} bytes) > file" "$c" "$c"
row "cat mesh > file && sync file" "$cs" "$c"
row "normpack encode mesh -> .npk (16 bits)" "$e" "$c"
row "normpack decode .npk -> mesh .ply" "$d" "$c"
row "cat raw normals ($(stat -c %s "$raw") bytes) > file" "$rc" "$rc"
row "normpack encode .f32 -> .npk (16 bits)" "$re" "$rc"
row "normpack decode .npk -> .f32" "$rd" "$rc"
