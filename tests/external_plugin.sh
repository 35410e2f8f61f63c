#!/usr/bin/env bash
# Builds examples/toy_plugin out of tree against the build tree's package config, loads it with
# --plugin, runs its scene and checks the physics: speeds decay as exp(-gamma t) within 1% (the
# kick-drift-kick step of a velocity-dependent force has an O(gamma dt) = 1% rate error here).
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
