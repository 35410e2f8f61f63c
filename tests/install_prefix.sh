#!/usr/bin/env bash
# Installs the build tree to a temporary prefix and runs the installed binary there with
# LD_LIBRARY_PATH unset (its install RPATH finds libmeniscus.so), then builds the out-of-tree
# example plugin against the installed package config and runs its scene with the installed binary.
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
bin="$work/prefix/bin/meniscus"
listing=$(env -u LD_LIBRARY_PATH "$bin" plugins)  # (not piped into grep -q: pipefail and SIGPIPE)
grep -q "^quintic_spline" <<<"$listing"
cmake -S "$src/examples/toy_plugin" -B "$work/toy" -DMeniscus_DIR="$work/prefix/lib/cmake/Meniscus" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/toy" >/dev/null
env -u LD_LIBRARY_PATH "$bin" run "$src/examples/toy_plugin/scene.json" --plugin "$work/toy/libtoy_plugin.so" --out "$work/run" --no-progress
grep -q '"status": "completed"' "$work/run/summary.json"
echo "installed binary and plugin example ran from $work/prefix"
