#!/usr/bin/env bash
# The field contract end to end: tests/plugins/undeclared_field builds out of tree, and its equation
# fetches rho without declaring it. With MENISCUS_CHECK_FIELDS=1 the run must stop with an error
# naming the equation and the field; without it (a Release build) the same run completes.
set -euo pipefail
src=$1 build=$2 bin=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -S "$src/tests/plugins/undeclared_field" -B "$work/build" -DMeniscus_DIR="$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
lib="$work/build/libundeclared_field.so"
args=(run "$src/examples/toy_plugin/scene.json" --plugin "$lib" --no-progress --set time.tf=0.1 --set time.dt=0.01
      --set scheme.stages.0.equations.0.type=undeclared_read)
"$bin" "${args[@]}" --out "$work/plain" >"$work/plain.log" 2>&1 || { cat "$work/plain.log"; exit 1; }
set +e
MENISCUS_CHECK_FIELDS=1 "$bin" "${args[@]}" --out "$work/checked" >"$work/checked.log" 2>&1
rc=$?
set -e
cat "$work/checked.log"
[ "$rc" -ne 0 ]
grep -q "equation forces/.* uses field 'rho', which its fields() does not declare" "$work/checked.log"
