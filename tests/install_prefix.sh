#!/usr/bin/env bash
# Installs the build tree to a temporary prefix and runs the installed binary there with
# LD_LIBRARY_PATH unset (its install RPATH finds libmeniscus.so), then builds the out-of-tree
# example plugin against the installed package config and runs its scene with the installed binary, and its
# surface-tension variant (built on the installed <meniscus/surface_tension.hpp>) against the built-in csf_force.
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
# The example's surface-tension variant, built on the installed <meniscus/surface_tension.hpp>: unclipped,
# the static droplet's series is the built-in csf_force's byte for byte; clipped to kappa = 1 (1/R = 4),
# the Laplace jump falls below half.
drop=("$src/scenes/static_droplet.json" --no-progress --set dx=0.05 --set time.tf=0.1 --set output.vtk=false)
capped='scheme.stages.forces.equations.0={"type": "capped_csf_force"}'
env -u LD_LIBRARY_PATH "$bin" run "${drop[@]}" --out "$work/csf" >/dev/null 2>&1
env -u LD_LIBRARY_PATH "$bin" run "${drop[@]}" --plugin "$work/toy/libtoy_plugin.so" --set "$capped" --out "$work/capped" >/dev/null 2>&1
cmp "$work/csf/series.csv" "$work/capped/series.csv"
env -u LD_LIBRARY_PATH "$bin" run "${drop[@]}" --plugin "$work/toy/libtoy_plugin.so" --set "$capped" \
  --set scheme.stages.forces.equations.0.kappa_max=1 --out "$work/clipped" >/dev/null 2>&1
dp() { sed -n 's/.*"dp": *\([-0-9.eE+]*\).*/\1/p' "$1/summary.json" | head -1; }
echo "static droplet dp: csf_force $(dp "$work/csf"), capped_csf_force $(dp "$work/capped"), kappa_max = 1 $(dp "$work/clipped")"
awk -v a="$(dp "$work/csf")" -v c="$(dp "$work/clipped")" 'BEGIN { exit !(a > 3 && c < a / 2) }'
echo "installed binary and plugin example ran from $work/prefix"
