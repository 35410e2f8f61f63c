#!/usr/bin/env python3
"""Instructions and cache misses per particle-step of each part of a step, counted by valgrind's
cachegrind instead of timed: the counts do not change from one run to the next, so two builds can be
compared on a machine whose speed wanders by 10-20% (wall-time A/B runs there need many alternations
to see a 5% change, and still mislead).

    python3 scripts/cache_profile.py [--build DIR] [--compare DIR] [--dx 0.01] [--steps 4 12] [--set KEY=VALUE ...]

Runs the issue-6 target case (static droplet, csf, quintic spline, h = 1.3 dx, one thread, no output)
twice under `valgrind --tool=cachegrind`, with a short and a longer step count, and reports the
difference per particle-step, so the set-up (scene, first neighbour build, first touch) drops out.
The simulated caches are a 32 kB L1 and a 512 kB L2 as the last level (--D1=32768,8,64
--LL=524288,8,64): the pair arrays (j, r, w, f) miss both, and an L2 miss is what costs time here.
Columns: Ir = instructions; D1 = L1 data misses (reads + writes); L2 = last-level misses, in bytes
(64 per line). --build DIR (default build) takes DIR/bin/meniscus and DIR/libmeniscus.so (or copies
of them in DIR); --compare DIR adds a second build and the ratio of its counts.
Needs valgrind (apt-get install -y valgrind). At dx = 0.01 (1e4 particles) each run takes a minute or two.
"""
import argparse
import collections
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = ["scheme=csf", "kernel=quintic_spline", "h_over_dx=1.3", "output.vtk=false", "output.every=1e9"]
# Function-name patterns -> the part of the step they belong to (first match wins); the names are
# those of the summary.json timers where there is one.
PARTS = [
    (r"NeighbourSearch<\d>::select|partition_rows|share_band_ends", "neighbours: select"),
    (r"NeighbourSearch<\d>::build|NeighbourSearch<\d>::set_geometry|__introsort_loop<int\*", "neighbours: build"),
    (r"refresh_neighbours|wrap_positions", "neighbours: displacement check, wrap"),
    (r"Kernel|kernels::", "kernel"),
    (r"morton_order|Simulation<\d>::reorder|ParticleStore<\d>::permute", "reorder"),
    (r"MorrisViscosity", "forces/morris_viscosity"),
    (r"PressureGradient", "forces/pressure_gradient"),
    (r"CsfForce", "forces/csf_force"),
    (r"BodyForce", "forces/body_force"),
    (r"InterfaceNormal", "normal/interface_normal"),
    (r"UnitNormal", "unit_normal/unit_normal"),
    (r"InterfaceCurvature", "curvature/interface_curvature"),
    (r"SmoothedColour", "eos_smoothing/smoothed_colour"),
    (r"EosIsothermal", "eos_smoothing/eos_isothermal"),
    (r"SummationDensity", "density/summation_density"),
    (r"Colour<", "density/colour"),
    (r"integrate::", "integrator"),
]


def locate(d):
    """(meniscus binary, folder holding libmeniscus.so) of a build folder or of a folder of copies."""
    for b in (os.path.join(d, "bin", "meniscus"), os.path.join(d, "meniscus")):
        if os.path.exists(b):
            lib = d if os.path.exists(os.path.join(d, "libmeniscus.so")) else os.path.dirname(os.path.dirname(b))
            return b, lib
    sys.exit(f"{d}: no bin/meniscus or meniscus in it")


def cachegrind(binary, libdir, dx, steps, sets, tmp, tag):
    """Runs one cachegrind measurement; returns ({function: [Ir, D1 misses, LL misses]}, particles)."""
    out = os.path.join(tmp, f"cg.{tag}")
    run_dir = os.path.join(tmp, f"run.{tag}")
    cmd = ["valgrind", "--tool=cachegrind", "--cache-sim=yes", "--D1=32768,8,64", "--LL=524288,8,64",
           f"--cachegrind-out-file={out}", binary, "run", os.path.join(ROOT, "scenes", "static_droplet.json"),
           "--out", run_dir, "--force", "--threads", "1", "--no-progress"]
    for s in TARGET + [f"dx={dx}", f"time.max_steps={steps}"] + sets:
        cmd += ["--set", s]
    env = dict(os.environ, LD_LIBRARY_PATH=libdir, MENISCUS_PATH=ROOT)
    print(f"[{tag}] {' '.join(cmd[:5])} ... --set time.max_steps={steps}", flush=True)
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        hint = ""
        if "unhandled instruction" in p.stderr or p.returncode == -signal.SIGILL:
            # valgrind 3.19 decodes no AVX-512: a -march=native build on an AVX-512 host stops at its first one.
            hint = ("\nvalgrind cannot decode an instruction of this build (AVX-512 from -march=native?). Profile a "
                    "build without it, e.g. cmake -S . -B build-v3 -DCMAKE_BUILD_TYPE=Release -DMENISCUS_NATIVE=OFF "
                    "-DCMAKE_CXX_FLAGS=-march=x86-64-v3 && cmake --build build-v3 --target meniscus, then --build build-v3")
        sys.exit(f"run failed ({p.returncode}):\n{p.stderr[-2000:]}{hint}")
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    events, fn, per = None, None, collections.defaultdict(lambda: [0, 0, 0])
    with open(out) as f:
        for line in f:
            if line.startswith("events:"):
                events = line.split()[1:]
                ix = {e: k for k, e in enumerate(events)}
            elif line.startswith("fn="):
                fn = line[3:].strip()
            elif line[:1].isdigit() and fn is not None:
                v = line.split()[1:]
                get = lambda e: int(v[ix[e]]) if ix[e] < len(v) else 0
                c = per[fn]
                c[0] += get("Ir")
                c[1] += get("D1mr") + get("D1mw")
                c[2] += get("DLmr") + get("DLmw")
    return per, summary["particles"], summary["steps"]


def demangle(names):
    if not shutil.which("c++filt"):
        return {n: n for n in names}
    p = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True)
    return dict(zip(names, p.stdout.splitlines()))


def by_part(per):
    names = demangle(list(per))
    parts = collections.defaultdict(lambda: [0, 0, 0])
    for fn, c in per.items():
        full = names.get(fn, fn)
        part = next((p for pat, p in PARTS if re.search(pat, full)), "other")
        for k in range(3):
            parts[part][k] += c[k]
    return parts


def measure(build, a, tmp, tag):
    binary, lib = locate(build)
    lo, hi = a.steps
    p_lo, n, s_lo = cachegrind(binary, lib, a.dx, lo, a.set, tmp, f"{tag}.{lo}")
    p_hi, _, s_hi = cachegrind(binary, lib, a.dx, hi, a.set, tmp, f"{tag}.{hi}")
    lo_parts, hi_parts = by_part(p_lo), by_part(p_hi)
    ps = n * (s_hi - s_lo)
    return {k: [(hi_parts[k][q] - lo_parts.get(k, [0, 0, 0])[q]) / ps for q in range(3)] for k in hi_parts}, n, s_hi - s_lo


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build folder (or a folder with copies of meniscus and libmeniscus.so)")
    ap.add_argument("--compare", metavar="DIR", help="a second build to compare with the first")
    ap.add_argument("--dx", type=float, default=0.01, help="lattice spacing of the static droplet (0.01: about 1e4 particles)")
    ap.add_argument("--steps", type=int, nargs=2, default=[4, 12], metavar=("SHORT", "LONG"), help="the two step counts")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a further scene override (repeatable)")
    a = ap.parse_args()
    if not shutil.which("valgrind"):
        sys.exit("valgrind not found: apt-get install -y valgrind")
    if a.steps[1] <= a.steps[0]:
        sys.exit("--steps: the second count must be larger than the first")
    tmp = tempfile.mkdtemp(prefix="cache_profile.")
    try:
        base, n, steps = measure(a.build, a, tmp, "a")
        other = measure(a.compare, a, tmp, "b")[0] if a.compare else None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"\nper particle-step, {n} particles, the difference of {a.steps[1]} and {a.steps[0]} steps ({steps} steps); "
          f"build {os.path.relpath(a.build)}" + (f" (a) against {os.path.relpath(a.compare)} (b)" if other else ""))
    head = f"{'part':40s}{'Ir':>10s}{'D1 miss':>10s}{'L2 B':>10s}"
    if other:
        head += f"{'Ir b/a':>9s}{'D1 b/a':>9s}{'L2 b/a':>9s}"
    print(head)
    keys = sorted(base, key=lambda k: -base[k][0])
    tot_a, tot_b = [0, 0, 0], [0, 0, 0]
    for k in keys + ([q for q in other if q not in base] if other else []):
        c = base.get(k, [0, 0, 0])
        row = f"{k:40s}{c[0]:10.0f}{c[1]:10.1f}{64 * c[2]:10.0f}"
        for q in range(3):
            tot_a[q] += c[q]
        if other:
            d = other.get(k, [0, 0, 0])
            for q in range(3):
                tot_b[q] += d[q]
            row += "".join(f"{d[q] / c[q]:9.3f}" if c[q] > 0 else f"{'':9s}" for q in range(3))
        if max(abs(c[0]), abs(other.get(k, [0])[0]) if other else 0) >= 1:
            print(row)
    row = f"{'total':40s}{tot_a[0]:10.0f}{tot_a[1]:10.1f}{64 * tot_a[2]:10.0f}"
    if other:
        row += "".join(f"{tot_b[q] / tot_a[q]:9.3f}" if tot_a[q] > 0 else "" for q in range(3))
    print(row)


if __name__ == "__main__":
    main()
