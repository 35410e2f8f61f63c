#!/usr/bin/env bash
# Builds examples/toy_plugin out of tree against the build tree's package config, loads it with
# --plugin, runs its scene and checks the physics: speeds decay as exp(-gamma t) within 1% (the
# kick-drift-kick step of a velocity-dependent force has an O(gamma dt) = 1% rate error here). Then
# the field contract: tests/plugins/undeclared_field fetches rho without declaring it; its run
# completes unchecked and stops, naming the equation and the field, with MENISCUS_CHECK_FIELDS=1.
set -euo pipefail
src=$1 build=$2 bin=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -S "$src/examples/toy_plugin" -B "$work/build" -DMeniscus_DIR="$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
lib="$work/build/libtoy_plugin.so"
listing=$("$bin" plugins --plugin "$lib")
grep -q "^linear_damping" <<<"$listing"
grep -q "^capped_csf_force" <<<"$listing"
"$bin" run "$src/examples/toy_plugin/scene.json" --plugin "$lib" --out "$work/run" --no-progress
err=$(sed -n 's/.*"decay_rate_rel_err": *\([-0-9.eE+]*\).*/\1/p' "$work/run/summary.json")
echo "decay_rate_rel_err = $err"
awk -v e="$err" 'BEGIN { exit !(e != "" && e < 1e-2) }'
# A path that is not a plugin library is refused with exit code 2.
set +e
"$bin" run "$src/examples/toy_plugin/scene.json" --plugin "$src/README.md" --out "$work/bad" >/dev/null 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] && [ ! -e "$work/bad" ]
# The field contract.
cmake -S "$src/tests/plugins/undeclared_field" -B "$work/undeclared" -DMeniscus_DIR="$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/undeclared" >/dev/null
cat >"$work/undeclared.json" <<'JSON'
{"name": "undeclared", "dim": 2, "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]}, "dx": 0.1,
 "h_over_dx": 1.3, "kernel": "quintic_spline", "fluids": [{"name": "fluid", "rho0": 1.0}],
 "regions": [{"shape": "all", "fluid": "fluid"}],
 "scheme": {"name": "undeclared", "integrator": "kick_drift_kick",
            "stages": [{"name": "eos", "equations": [{"type": "undeclared_read"}]}]},
 "time": {"tf": 0.05, "dt": 0.01}}
JSON
args=(run "$work/undeclared.json" --plugin "$work/undeclared/libundeclared_field.so" --no-progress)
"$bin" "${args[@]}" --out "$work/plain" >"$work/plain.log" 2>&1 || { cat "$work/plain.log"; exit 1; }
set +e
MENISCUS_CHECK_FIELDS=1 "$bin" "${args[@]}" --out "$work/checked" >"$work/checked.log" 2>&1
rc=$?
set -e
cat "$work/checked.log"
[ "$rc" -ne 0 ]
grep -q "equation eos/undeclared_read uses field 'rho', which its fields() does not declare" "$work/checked.log"
