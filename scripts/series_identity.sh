#!/usr/bin/env bash
# Byte-identity of series.csv between two builds, on every scene in scenes/: a refactoring that
# claims to change no result runs this (issue 36). Each scene runs a short time (--tf, default 0.02,
# output every tf/10, no VTK) on --threads (default 2) with each binary; series.csv must match byte
# for byte. The same binary run twice must match too, which the script checks first on one scene
# (static_droplet), so that a difference means the code, not the run.
#
# Usage: scripts/series_identity.sh [--tf T] [--threads N] [--out DIR] OLD NEW
#   OLD, NEW: a meniscus binary, or a git revision, which is built (Release) once in
#             build-identity/<rev> from a worktree of it.
# Example: scripts/series_identity.sh HEAD~3 build/bin/meniscus
# Exit status: 0 all identical, 1 a difference (each listed with its first differing line), 2 bad use.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tf=0.02 threads=2 out=
while [[ $# -gt 0 ]]; do
  case $1 in
    --tf) tf=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) break ;;
  esac
done
[[ $# -eq 2 ]] || { echo "usage: $0 [--tf T] [--threads N] [--out DIR] OLD NEW (binaries or git revisions)" >&2; exit 2; }
out=${out:-$(mktemp -d /tmp/series_identity.XXXXXX)}

# A binary path as given, or the binary built from a git revision.
binary_of() {
  if [[ -x $1 && ! -d $1 ]]; then echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; return; fi
  local rev
  rev=$(git -C "$root" rev-parse --verify --short "$1^{commit}" 2>/dev/null) ||
    { echo "$1 is neither an executable nor a git revision" >&2; exit 2; }
  local dir=$root/build-identity/$rev
  if [[ ! -x $dir/build/bin/meniscus ]]; then
    echo "building $1 ($rev) in $dir ..." >&2
    rm -rf "$dir/src"; mkdir -p "$dir"
    git -C "$root" worktree add -f --detach "$dir/src" "$rev" >/dev/null 2>&1
    cmake -S "$dir/src" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release -DMENISCUS_BUILD_TESTS=OFF -DMENISCUS_BUILD_BENCH=OFF >"$dir/cmake.log" 2>&1
    cmake --build "$dir/build" -j"$(nproc)" --target meniscus >>"$dir/cmake.log" 2>&1 ||
      { echo "build of $rev failed: $dir/cmake.log" >&2; exit 2; }
  fi
  echo "$dir/build/bin/meniscus"
}
old=$(binary_of "$1")
new=$(binary_of "$2")
# A binary copied away from its build still loads the library its RPATH names: two binaries that
# load the same libmeniscus.so would compare the library with itself.
lib_of() { ldd "$1" 2>/dev/null | awk '/libmeniscus\.so/ {print $3}'; }
if [[ -n $(lib_of "$old") && $(lib_of "$old") == $(lib_of "$new") ]]; then
  echo "$old and $new both load $(lib_of "$old"): give each its own build's binary" >&2
  exit 2
fi

run() {  # run BIN SCENE DIR
  mkdir -p "$(dirname "$3")"
  MENISCUS_PATH=$root "$1" run "$2" --out "$3" --force --threads "$threads" --no-progress --log-level error \
    --set time.tf="$tf" --set output.every="$(awk "BEGIN{print $tf/10}")" --set output.vtk=false >"$3.log" 2>&1 || true
}

echo "series.csv identity: $old vs $new; t_end $tf, $threads threads; runs in $out"
run "$new" "$root/scenes/static_droplet.json" "$out/repeat_a"
run "$new" "$root/scenes/static_droplet.json" "$out/repeat_b"
if ! cmp -s "$out/repeat_a/series.csv" "$out/repeat_b/series.csv"; then
  echo "the same binary gives two different series.csv on static_droplet: runs are not reproducible at $threads threads" >&2
  exit 1
fi
same=0 diff=0
for scene in "$root"/scenes/*.json; do
  name=$(basename "$scene" .json)
  run "$old" "$scene" "$out/old/$name"
  run "$new" "$scene" "$out/new/$name"
  a=$out/old/$name/series.csv b=$out/new/$name/series.csv
  if [[ ! -s $a || ! -s $b ]]; then
    echo "  DIFF      $name: no series.csv (old: $(tail -1 "$out/old/$name.log"); new: $(tail -1 "$out/new/$name.log"))"
    diff=$((diff + 1))
  elif cmp -s "$a" "$b"; then
    echo "  identical $name ($(($(wc -l <"$a") - 1)) rows)"
    same=$((same + 1))
  else
    line=$(cmp "$a" "$b" | awk '{print $NF}')
    echo "  DIFF      $name: first at line $line"
    echo "    old: $(sed -n "${line}p" "$a" | cut -c1-160)"
    echo "    new: $(sed -n "${line}p" "$b" | cut -c1-160)"
    diff=$((diff + 1))
  fi
done
echo "$same identical, $diff different"
[[ $diff -eq 0 ]]
