#!/usr/bin/env bash
# Step time of two builds, alternated run by run (old, new, old, new, ...) so that a drift of the
# machine's speed falls on both alike: the check that a refactoring leaves the step time unchanged
# within noise (issue 36). Prints each run's us/particle-step, the medians and new/old.
#
# Usage: bench/alternate.sh [--reps N] [--threads T] [--scene FILE] [--set PATH=VALUE ...] OLD NEW
#   OLD, NEW: meniscus binaries (scripts/series_identity.sh builds one from a git revision:
#             build-identity/<rev>/build/bin/meniscus).
#   Defaults: 5 pairs, 1 thread, scenes/square_droplet.json at dx = 0.005 (40000 particles) to t = 0.02.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
reps=5 threads=1 scene=$root/scenes/square_droplet.json
sets=(--set dx=0.005 --set time.tf=0.02)
user_sets=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --reps) reps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --set) user_sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) break ;;
  esac
done
[[ $# -eq 2 ]] || { echo "usage: $0 [--reps N] [--threads T] [--scene FILE] [--set P=V ...] OLD NEW" >&2; exit 2; }
[[ ${#user_sets[@]} -gt 0 ]] && sets=("${user_sets[@]}")
out=$(mktemp -d /tmp/alternate.XXXXXX)
trap 'rm -rf "$out"' EXIT
one() {  # one BIN -> us/particle-step
  OMP_NUM_THREADS=$threads MENISCUS_PATH=$root "$1" run "$scene" --out "$out/run" --force --threads "$threads" --no-progress \
    --log-level error "${sets[@]}" --set output.vtk=false --set output.every=1e9 >/dev/null 2>&1
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['us_per_particle_step'])" "$out/run/summary.json"
}
echo "alternating $reps pairs, $threads thread(s): $(basename "$scene") ${sets[*]}"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
old_t=() new_t=()
for ((r = 1; r <= reps; ++r)); do
  a=$(one "$1"); b=$(one "$2")
  old_t+=("$a"); new_t+=("$b")
  printf '  pair %d: old %.4f  new %.4f us/particle-step\n' "$r" "$a" "$b"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "${old_t[*]}" "${new_t[*]}" <<'EOF'
import statistics, sys
o = [float(v) for v in sys.argv[1].split()]
n = [float(v) for v in sys.argv[2].split()]
mo, mn = statistics.median(o), statistics.median(n)
spread = max(max(o) - min(o), max(n) - min(n)) / mo
print(f"median old {mo:.4f}, new {mn:.4f} us/particle-step: new/old = {mn / mo:.3f} (run-to-run spread {100 * spread:.1f}% of old)")
EOF
