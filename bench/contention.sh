#!/usr/bin/env bash
# Runs on a machine that is doing other things at once (issue 37): throughput of two default runs one
# after the other against the same two at once, and of one run alone against one beside a busy loop.
#
#   bash bench/contention.sh [--bin PATH] [--repeat N] [--steps S] [--dx DX] [--out FILE] [--compare]
#
# --compare also measures, with the same repeats, libgomp's default spin (GOMP_SPINCOUNT=300000, what every
# run had before the command line set a short one) and OMP_WAIT_POLICY=passive, as "variants" in the JSON.
# Each run is `meniscus run scenes/static_droplet.json --set dx=DX --set time.max_steps=S
# --set output.vtk=false --set output.every=1e9` at the default thread count (all usable cores);
# its cost is us per particle-step from summary.json (the step loop only). Prints, per repeat,
#   concurrent slowdown  = (wall of the two at once) / (wall of the two one after the other)
#                          (1 = the machine shared perfectly, 0.5 = the two overlapped for free)
#   busy-core slowdown   = (us/particle-step beside `yes` on one core) / (us/particle-step alone)
# and writes them as JSON (default build/contention.json) for scripts/perf_report.py.
set -euo pipefail

ARGS="$*"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="$ROOT/build/bin/meniscus"
REPEAT=3
STEPS=300
DX=0.01
OUT="$ROOT/build/contention.json"
COMPARE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) BIN="$2"; shift 2 ;;
    --repeat) REPEAT="$2"; shift 2 ;;
    --steps) STEPS="$2"; shift 2 ;;
    --dx) DX="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --compare) COMPARE=1; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "unknown option: $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$BIN" ] || { echo "no $BIN: build first (cmake --build build)" >&2; exit 2; }
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"; kill $(jobs -p) 2>/dev/null || true' EXIT

one() {  # one() OUTDIR: a default run of the benchmark case
  "$BIN" run "$ROOT/scenes/static_droplet.json" --no-progress --force --out "$1" --set dx="$DX" \
    --set time.max_steps="$STEPS" --set output.vtk=false --set output.every=1e9 > "$1.log" 2>&1
}
us() { "$PY" -c "import json,sys; print(json.load(open(sys.argv[1]+'/summary.json'))['us_per_particle_step'])" "$1"; }
now() { date +%s.%N; }

one "$TMP/warm"  # page cache, CPU frequency
rows=()
for r in $(seq "$REPEAT"); do
  t0=$(now); one "$TMP/a"; one "$TMP/b"; t1=$(now)
  one "$TMP/c" & pc=$!; one "$TMP/d" & pd=$!; wait $pc $pd; t2=$(now)
  one "$TMP/alone"
  (taskset -c 0 yes > /dev/null) & yp=$!
  sleep 0.2
  one "$TMP/busy"
  kill $yp; wait $yp 2>/dev/null || true
  seq_s=$("$PY" -c "print($t1 - $t0)"); par_s=$("$PY" -c "print($t2 - $t1)")
  rows+=("$seq_s $par_s $(us "$TMP/a") $(us "$TMP/c") $(us "$TMP/d") $(us "$TMP/alone") $(us "$TMP/busy")")
  threads=$("$PY" -c "import json; print(json.load(open('$TMP/alone/summary.json'))['threads'])")
  busy_warned=$(grep -c "machine busy" "$TMP/busy.log" || true)
done
printf '%s\n' "${rows[@]}" | "$PY" -c '
import json, os, platform, sys
rows = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
out = []
print("%6s %12s %12s %19s %9s %14s %13s" % ("repeat", "sequential_s", "concurrent_s", "concurrent_slowdown", "us_alone",
                                             "us_beside_busy", "busy_slowdown"))
for i, (s, p, ua, uc, ud, ual, ub) in enumerate(rows):
    out.append({"sequential_s": s, "concurrent_s": p, "concurrent_slowdown": p / s, "us_sequential": ua,
                "us_concurrent": [uc, ud], "us_alone": ual, "us_beside_busy": ub, "busy_slowdown": ub / ual})
    print(f"{i:>6} {s:12.3f} {p:12.3f} {p / s:19.3f} {ual:9.3f} {ub:14.3f} {ub / ual:13.3f}")
med = lambda k: sorted(o[k] for o in out)[len(out) // 2]
print("median concurrent slowdown %.3f (done when <= 1.25), busy-core slowdown %.3f (done when <= 2), lone run %.3f "
      "us/particle-step" % (med("concurrent_slowdown"), med("busy_slowdown"), med("us_alone")))
import subprocess, time
rev = subprocess.run(["git", "-C", sys.argv[5], "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True).stdout.strip()
json.dump({"command": ("bash bench/contention.sh " + sys.argv[4]).strip(), "threads": int(sys.argv[1]),
           "date": time.strftime("%Y-%m-%d %H:%M"), "git_revision": rev, "steps": int(sys.argv[6]),
           "busy_warned": int(sys.argv[2]), "env": {k: os.environ[k] for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "OMP_NUM_THREADS") if k in os.environ},
           "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine()), "cores": os.cpu_count(), "rows": out,
           "median_concurrent_slowdown": med("concurrent_slowdown"), "median_busy_slowdown": med("busy_slowdown"),
           "median_us_alone": med("us_alone")}, open(sys.argv[3], "w"), indent=1)
' "$threads" "$busy_warned" "$OUT" "$ARGS" "$ROOT" "$STEPS"
if [ "$COMPARE" = 1 ]; then
  for v in "GOMP_SPINCOUNT=300000" "OMP_WAIT_POLICY=passive"; do
    echo "--- $v"
    env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY "$v" bash "$0" --bin "$BIN" --repeat "$REPEAT" --steps "$STEPS" --dx "$DX" \
      --out "$TMP/variant.json" | tail -2 | head -1
    "$PY" -c "
import json, sys
c = json.load(open(sys.argv[1])); v = json.load(open(sys.argv[2]))
c.setdefault('variants', []).append({'label': sys.argv[3], **{k: v[k] for k in ('median_concurrent_slowdown', 'median_busy_slowdown', 'median_us_alone')}})
json.dump(c, open(sys.argv[1], 'w'), indent=1)" "$OUT" "$TMP/variant.json" "$v"
  done
fi
echo "-> $OUT"
