#!/usr/bin/python3
"""Measures the speed, memory, output overhead and thread scaling of Meniscus and writes the raw
figures as JSON (default build/perf_report.json) for scripts/perf_report.py, which renders
docs/performance.md from them. Nothing here writes a report.

    /usr/bin/python3 scripts/perf_measure.py [--quick | --full] [--no-bench] [--no-runs] [--repeat N] [--keep] [--out FILE]

Needs a Release build (build/bin/meniscus, build/bin/meniscus_bench). The default set takes about
10-15 minutes on 2 cores; --quick is a smoke test (small sizes, minutes, figures not meaningful);
--full adds the Google Benchmark cases at 1e6 particles, in 3D, the droplet-shaped neighbour builds
and the cost against N with the three sizes in turn in one process (BM_SizeAlternation, about 3
minutes); --repeat N runs each `meniscus run` scaling configuration N times, interleaved, and keeps
the fastest (a shared machine's speed wanders by 10-20% over minutes; every run is kept).
"""
import argparse
import datetime
import glob
import json
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin", "meniscus")
BENCH = os.path.join(ROOT, "build", "bin", "meniscus_bench")
RAW_JSON = os.path.join(ROOT, "build", "perf_report.json")  # the raw figures of the last measurement


def sh(cmd):
    return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout


def loadavg():
    return tuple(float(v) for v in open("/proc/loadavg").read().split()[:3])


def cpu_account():
    """(busy, steal) CPU seconds of the whole machine from /proc/stat, and this script's own CPU
    seconds (itself and its finished children). The difference of two readings tells how much
    CPU time other processes took meanwhile, which the load average cannot: it counts our own
    runs too, so a two-thread run shows as load 2 on an otherwise idle machine."""
    try:
        f = [int(v) for v in open("/proc/stat").readline().split()[1:]]
        hz = os.sysconf("SC_CLK_TCK")
        busy = (f[0] + f[1] + f[2] + f[5] + f[6]) / hz  # user nice system irq softirq (guest is in user)
        steal = (f[7] if len(f) > 7 else 0) / hz
    except (OSError, ValueError, IndexError):
        return None
    own = sum(getattr(resource.getrusage(w), k) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
              for k in ("ru_utime", "ru_stime"))
    return dict(busy=busy, steal=steal, own=own)


def others_share(c0, c1, wall):
    """CPU time of other processes (and the hypervisor's steal) between two cpu_account() readings,
    as a fraction of one core over the wall time."""
    if not c0 or not c1 or wall <= 0:
        return None
    return dict(others=max(0.0, (c1["busy"] - c0["busy"]) - (c1["own"] - c0["own"])) / wall,
                steal=(c1["steal"] - c0["steal"]) / wall)


def cache_value(cache, key):
    for line in cache.splitlines():
        if line.startswith(key + ":"):
            return line.split("=", 1)[1]
    return "unknown"


def machine():
    lscpu = sh("lscpu")
    field = lambda k: next((l.split(":", 1)[1].strip() for l in lscpu.splitlines() if l.startswith(k + ":")), "unknown")
    try:
        cache = open(os.path.join(ROOT, "build", "CMakeCache.txt")).read()
    except OSError:
        cache = ""
    comp = cache_value(cache, "CMAKE_CXX_COMPILER")
    cxx_version = sh(f"{shlex.quote(comp)} --version").splitlines()[:1] if comp != "unknown" else []
    rev = sh(f"git -C {shlex.quote(ROOT)} rev-parse --short=12 HEAD").strip()
    dirty = sh(f"git -C {shlex.quote(ROOT)} status --porcelain --untracked-files=no").strip()
    # The CPU's generation and vector width: the same "AMD EPYC" has come with and without AVX-512
    # on different days, and the step's cost moves with it.
    flags = field("Flags").split()
    simd = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "no AVX2"
    # The project's own options (CMakeLists.txt add_compile_options at top level, e.g. -fno-trapping-math).
    try:
        lists = open(os.path.join(ROOT, "CMakeLists.txt")).read().splitlines()
    except OSError:
        lists = []
    project_opts = " ".join(l[len("add_compile_options("):l.rindex(")")] for l in lists if l.startswith("add_compile_options(") and ")" in l)
    # Options of single files (set_source_files_properties), as the build used them: the Makefiles
    # list them in each target's flags.make ("# Custom options: <object>_OPTIONS = ...").
    per_file = {}
    for fm in sorted(glob.glob(os.path.join(ROOT, "build", "CMakeFiles", "*.dir", "flags.make"))):
        for l in open(fm).read().splitlines():
            mo = re.match(r"# Custom options: CMakeFiles/[^/]+\.dir/(.+)\.o_OPTIONS = (.+)$", l)
            if mo:
                per_file.setdefault(mo.group(2).strip(), []).append(mo.group(1))
    file_opts = "; ".join(f"`{o}` on {', '.join(files)}" for o, files in per_file.items())
    return dict(
        cpu=f"{field('Model name')} (family {field('CPU family')}, model {field('Model')}, {simd})", cpus=field("CPU(s)"),
        threads_per_core=field("Thread(s) per core"), project_opts=project_opts or "none", file_opts=file_opts,
        mem=sh("free -g | awk '/^Mem:/ {print $2}'").strip() + " GiB",
        os=sh("uname -srm").strip(),
        cxx=comp, cxx_version=cxx_version[0] if cxx_version else "unknown",
        build_type=cache_value(cache, "CMAKE_BUILD_TYPE"),
        flags_release=cache_value(cache, "CMAKE_CXX_FLAGS_RELEASE"), flags=cache_value(cache, "CMAKE_CXX_FLAGS"),
        native=cache_value(cache, "MENISCUS_NATIVE"),
        rev=rev + (" (with uncommitted changes to tracked files: " + ", ".join(l.split(maxsplit=1)[-1] for l in dirty.splitlines()) + ")" if dirty else ""),
        binaries=binaries(), date=datetime.datetime.now().isoformat(timespec="minutes"))


def binaries():
    """Build times of the binaries measured (others may rebuild the tree between runs)."""
    out = {}
    for rel in ("build/bin/meniscus", "build/bin/meniscus_bench", "build/libmeniscus.so"):
        try:
            out[rel] = datetime.datetime.fromtimestamp(os.path.getmtime(os.path.join(ROOT, rel))).isoformat(timespec="seconds")
        except OSError:
            pass
    return out


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')} load {loadavg()[0]:.2f}] {msg}", flush=True)


# ---------------------------------------------------------------- Google Benchmark

def bench(filt, one_thread_env=False, policy=None, extra=()):
    """Runs meniscus_bench on a filter; returns (benchmarks, context, load before, load after, command)."""
    cmd = [BENCH, f"--benchmark_filter={filt}", "--benchmark_format=json", *extra]
    env = dict(os.environ)
    if one_thread_env:
        env["OMP_NUM_THREADS"] = "1"
    if policy:
        env["OMP_WAIT_POLICY"] = policy
    shown = ("OMP_NUM_THREADS=1 " if one_thread_env else "") + (f"OMP_WAIT_POLICY={policy} " if policy else "") + \
        "build/bin/meniscus_bench " + " ".join(shlex.quote(c) for c in cmd[1:])
    log(shown)
    la0 = loadavg()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    la1 = loadavg()
    if p.returncode != 0:
        log(f"meniscus_bench failed ({p.returncode}): {p.stderr[-400:]}")
        return [], {}, la0, la1, shown
    js = json.loads(p.stdout)
    return [b for b in js["benchmarks"] if b.get("run_type", "iteration") == "iteration"], js["context"], la0, la1, shown


def parse_step(b):
    parts = b["name"].split("/")  # BM_Step<D>/scheme/N/threads/...
    return dict(dim=int(parts[0][-2]), scheme=b.get("label", parts[1]), n_req=int(parts[2]), threads=int(parts[3]),
                particles=int(b["particles"]), us=b["us_per_particle_step"], us_plain=b.get("us_per_particle_step_plain"),
                us_reorder=b.get("us_per_particle_reorder_step"), reordered=b.get("reordered", 1), bytes=b["bytes_per_particle"],
                pairs=b.get("pairs_per_particle"), iterations=b["iterations"],
                cpu_over_real=b["cpu_time"] / b["real_time"] if b["real_time"] else None,
                shares={k[6:]: v for k, v in b.items() if k.startswith("share_")})


# ---------------------------------------------------------------- meniscus run

def run(scene, sets, threads, tmp, tag, policy=None):
    """One `meniscus run`; returns the summary plus the child's peak RSS and CPU seconds. policy:
    OMP_WAIT_POLICY for the child (None: as inherited, libgomp's default spin-then-sleep)."""
    out = os.path.join(tmp, tag)
    cmd = [BIN, "run", scene, "--out", out, "--force", "--no-progress", "--threads", str(threads)] + sum([["--set", s] for s in sets], [])
    env = dict(os.environ)
    if policy:
        env["OMP_WAIT_POLICY"] = policy
    shown = (f"OMP_WAIT_POLICY={policy} " if policy else "") + \
        f"build/bin/meniscus run {scene} --threads {threads} --no-progress " + " ".join("--set " + shlex.quote(s) for s in sets)
    la0 = loadavg()
    t0 = time.time()
    with open(os.path.join(tmp, tag + ".log"), "w") as f:
        p = subprocess.Popen(cmd, cwd=ROOT, stdout=f, stderr=subprocess.STDOUT, env=env)
        _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    elapsed = time.time() - t0
    la1 = loadavg()
    try:
        s = json.load(open(os.path.join(out, "summary.json")))
    except OSError:
        s = {}
    if p.returncode != 0 or not s:
        log(f"run failed ({p.returncode}): {shown}: {open(os.path.join(tmp, tag + '.log')).read()[-300:]}")
    s["_rss_bytes"] = ru.ru_maxrss * 1024
    s["_cpu_s"] = ru.ru_utime + ru.ru_stime
    s["_elapsed_s"] = elapsed
    s["_load"] = (la0, la1)
    s["_cmd"] = shown
    s["_rc"] = p.returncode
    s["_series_rows"] = 0
    s["_policy"] = policy
    try:
        s["_series_rows"] = max(0, sum(1 for _ in open(os.path.join(out, "series.csv"))) - 1)
    except OSError:
        pass
    return s


NO_OUTPUT = ["output.vtk=false", "output.every=1e9"]


def step_schemes():
    """The schemes of bench/bench_main.cpp's BM_Step, in its order: wcsph, csf, then the other schemes tagged "seed" by name."""
    seed = []
    for f in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "schemes", "*.json"))):
        with open(f) as fh:
            if "seed" in json.load(fh).get("tags", []):
                seed.append(os.path.splitext(os.path.basename(f))[0])
    return ["wcsph", "csf"] + [s for s in seed if s != "csf"]


STEP_SCHEMES = step_schemes()
CONFIGS = [(1, None), (2, None), (2, "passive")]  # threads, OMP_WAIT_POLICY


def neighbour_share(summary):
    """A run's share of the loop in neighbour search (list builds, pair selection) and reordering."""
    t = summary["timings_s"]
    return (t.get("neighbours", 0) + t.get("reorder", 0)) / summary["loop_s"]


def cfg_label(threads, policy):
    return f"{threads} thread{'s' if threads > 1 else ''}" + (f", OMP_WAIT_POLICY={policy}" if policy else "")
TARGET = ["scheme=csf", "kernel=quintic_spline", "h_over_dx=1.3"]  # the case on scenes/static_droplet.json


def mean_dt(probe):
    """The mean time step of a probe run's summary (output every 100 steps is 100 of them)."""
    return probe.get("t_end", 0) / max(1, probe.get("steps", 1))


def measure(a):
    """Runs every measurement; returns the raw figures (also saved as build/perf_report.json)."""
    repeat = max(1, a.repeat)  # scaling runs per configuration (--repeat)
    m = machine()
    la_start = loadavg()
    t_start = time.time()
    cpu_start = cpu_account()
    tmp = tempfile.mkdtemp(prefix="perf_report.")
    loads = []  # (what, load before, load after)

    # ---- Google Benchmark: full step per scheme at 1e4 / 1e5 (1 and 2 threads), neighbour build.
    steps_b, nb_b, sel_b, reb_b, bw_b, alt_b, size_b, bench_cmds, bench_ctx = [], [], [], [], [], [], [], [], {}
    if not a.no_bench:
        # The machine's memory bandwidth with one and two threads (the ceiling of the passes that
        # stream pair arrays), three repetitions each, every one kept.
        what = "memory bandwidth, one and two threads"
        bs, ctx, la0, la1, shown = bench(r"^BM_MemoryBandwidth/", extra=["--benchmark_repetitions=3"])
        bench_ctx = ctx or bench_ctx
        bench_cmds.append((what, shown, la0, la1))
        loads.append((f"meniscus_bench: {what}", la0, la1))
        for b in bs:
            parts = b["name"].split("/")
            bw_b.append(dict(kind=b.get("label", parts[1]), threads=int(parts[2]), gbs=b["GB_per_s"]))
        # Two-thread cases twice: with libgomp's default waiting (what a user gets) and with
        # OMP_WAIT_POLICY=passive (see the scaling section). Passive alone hid the scaling: on this
        # VM a sleeping thread takes of the order of a millisecond to wake, and a step has a few
        # tens of parallel loops.
        sizes = ["10000"] + ([] if a.quick else ["100000"]) + (["1000000"] if a.full else [])
        groups = []
        for n in sizes:
            sch = "[0-9]+"
            groups.append((f"step, 2D, {n} particles, one thread", rf"^BM_Step<2>/{sch}/{n}/1/", False, None))
            groups.append((f"step, 2D, {n} particles, two threads", rf"^BM_Step<2>/{sch}/{n}/2/", False, None))
            groups.append((f"step, 2D, {n} particles, two threads, passive", rf"^BM_Step<2>/{sch}/{n}/2/", False, "passive"))
        if a.full:
            groups.append(("step, 3D, 1e5 particles, wcsph and csf, one thread", r"^BM_Step<3>/[0-9]+/[0-9]+/1/", False, None))
            groups.append(("step, 3D, 1e5 particles, wcsph and csf, two threads", r"^BM_Step<3>/[0-9]+/[0-9]+/2/", False, None))
            groups.append(("step, 3D, 1e5 particles, wcsph and csf, two threads, passive", r"^BM_Step<3>/[0-9]+/[0-9]+/2/", False, "passive"))
            groups.append(("neighbour build, one thread", r"^BM_NeighbourBuild<", True, None))
        else:
            groups.append(("neighbour build, one thread, uniform", r"^BM_NeighbourBuild<2>/10000/0/" if a.quick else
                           r"^BM_NeighbourBuild<(2>/[0-9]+|3>/(10000|100000))/0/", True, None))
        # The two-thread speedup inside one process: one and two threads alternating every 50 steps.
        alt_sizes = "10000" if a.quick else "10000|100000|1000000" if a.full else "10000|100000"
        groups.append(("two-thread speedup, one and two threads alternating in one process",
                       rf"^BM_ThreadAlternation<2>/{STEP_SCHEMES.index('csf')}/({alt_sizes})/", False, None))
        if a.full:  # the cost against N inside one process: 1e4, 1e5 and 1e6 in turn
            groups.append(("flat cost, the three sizes alternating in one process, one and two threads",
                           r"^BM_SizeAlternation<2>/", False, None))
        groups.append(("pair selection from a Verlet list, one thread", r"^BM_NeighbourSelect<2>/" if a.quick else r"^BM_NeighbourSelect<", True, None))
        groups.append(("Verlet rebuild between reorders, one thread", r"^BM_VerletRebuild<2>/10000/" if a.quick else r"^BM_VerletRebuild<", True, None))
        for what, filt, one, policy in groups:
            bs, ctx, la0, la1, shown = bench(filt, one, policy)
            bench_ctx = ctx or bench_ctx
            bench_cmds.append((what, shown, la0, la1))
            loads.append((f"meniscus_bench: {what}", la0, la1))
            for b in bs:
                if b["name"].startswith("BM_Step"):
                    steps_b.append(dict(parse_step(b), policy=policy))
                elif b["name"].startswith("BM_ThreadAlternation"):
                    alt_b.append(dict(scheme=b.get("label", "csf"), particles=int(b["particles"]), rounds=b["iterations"],
                                      steps=int(b["steps_per_segment"]), speedup=b["speedup"], lo=b["speedup_min"],
                                      hi=b["speedup_max"], us1=b["us_per_particle_step_1"], us2=b["us_per_particle_step_2"],
                                      wall_s=b["real_time"] * b["iterations"] / 1000,
                                      parts={k[len("speedup:"):]: (b.get("share_1:" + k[len("speedup:"):]), v)
                                             for k, v in b.items() if k.startswith("speedup:")}))
                elif b["name"].startswith("BM_SizeAlternation"):
                    us = {int(k.split(":")[1]): v for k, v in b.items() if k.startswith("us_per_particle_step:")}
                    seg = {int(k.split(":")[1]): int(v) for k, v in b.items() if k.startswith("steps_per_segment:")}
                    size_b.append(dict(threads=int(b["name"].split("/")[1]), rounds=b["iterations"], spread=b["spread"],
                                       lo=b["spread_min"], hi=b["spread_max"], us=us, steps=seg,
                                       wall_s=b["real_time"] * b["iterations"] / 1000))
                elif b["name"].startswith("BM_VerletRebuild"):
                    parts = b["name"].split("/")
                    reb_b.append(dict(dim=int(parts[0][-2]), particles=int(b["particles"]), moved=int(parts[2]) / 100,
                                      candidates=b["candidates"], ns=b["ns_per_particle"]))
                elif b["name"].startswith("BM_NeighbourSelect"):
                    parts = b["name"].split("/")
                    sel_b.append(dict(dim=int(parts[0][-2]), particles=int(b["particles"]), skin=int(parts[2]) / 100,
                                      candidates=b["candidates"], neighbours=b["neighbours"], ns=b["ns_per_particle"]))
                else:
                    parts = b["name"].split("/")
                    nb_b.append(dict(dim=int(parts[0][-2]), particles=int(b["particles"]), droplet=parts[2] == "1",
                                     neighbours=b["neighbours"], ns=b["ns_per_particle"]))

    # ---- meniscus run measurements.
    mem, outp, outp_big, scal, skipped, nshare = [], [], [], [], [], []
    out_every = None
    prof = None
    if not a.no_runs:
        schemes = sorted(os.path.splitext(f)[0] for f in os.listdir(os.path.join(ROOT, "schemes")) if f.endswith(".json"))
        # (a) memory: every scheme on the static droplet at two sizes; peak RSS of the child.
        small_dx, big_dx = (0.04, 0.01) if a.quick else (0.02, 0.004)
        log("memory: every scheme, static droplet, two sizes")
        la0 = loadavg()
        # A scheme the static droplet cannot run (one with walls: the droplet has none) runs on the
        # first scene that names it, with that scene's constants.
        named = {}
        for f in sorted(os.listdir(os.path.join(ROOT, "scenes"))):
            if f.endswith(".json"):
                try:
                    named.setdefault(json.load(open(os.path.join(ROOT, "scenes", f))).get("scheme"), f"scenes/{f}")
                except (OSError, ValueError):
                    pass
        for s in schemes:
            r = {}
            scene, const = "scenes/static_droplet.json", ["constants.p_b=0"]
            for tag, dx in (("small", small_dx), ("big", big_dx)):
                def sets():
                    return [f"scheme={s}", "kernel=quintic_spline", "h_over_dx=1.3", *const, f"dx={dx}", "time.max_steps=3"] + NO_OUTPUT
                r[tag] = run(scene, sets(), 1, tmp, f"mem_{s}_{tag}")
                if tag == "small" and r[tag]["_rc"] == 2 and named.get(s, scene) != scene:
                    scene, const = named[s], []
                    log(f"memory: {s} does not run on the static droplet (exit 2): on {scene}, which names it")
                    r[tag] = run(scene, sets(), 1, tmp, f"mem_{s}_{tag}")
            r["scene"] = scene
            mem.append((s, r))
        loads.append(("memory runs (every scheme, 2 sizes, 3 steps each)", la0, loadavg()))

        # (b) output overhead: square droplet (10000 particles), output every 100 steps vs none.
        n_steps = 300 if a.quick else 1000
        base_sets = ["time.max_steps=%d" % n_steps] + (["dx=0.02"] if a.quick else [])
        log("output overhead: square droplet, output every 100 steps vs none")
        out_every = 100 * mean_dt(run("scenes/square_droplet.json", base_sets + NO_OUTPUT, 1, tmp, "out_probe"))
        la0 = loadavg()
        # Two threads with passive waiting only: with libgomp's default spinning, a second thread on
        # a loaded 2-core machine makes the runs 10x slower and the comparison pure noise.
        # Alternated, best of each kind: on this VM two runs of the same kind differed by up to 18%
        # (8.54 and 10.1 s without output), four times the 5% being judged, so a third pair, and
        # more with --repeat.
        out_reps = 2 if a.quick else max(3, repeat)
        for threads, policy in ((1, None), (2, "passive")):
            res = {"none": [], "every100": []}
            for k in range(out_reps):
                res["none"].append(run("scenes/square_droplet.json", base_sets + NO_OUTPUT, threads, tmp, f"out_none_{threads}_{k}", policy))
                res["every100"].append(run("scenes/square_droplet.json", base_sets + [f"output.every={out_every:.6g}"], threads, tmp,
                                           f"out_every_{threads}_{k}", policy))
            outp.append(((threads, policy), res))
        loads.append((f"output overhead runs (square droplet, {n_steps} steps, 1 thread and 2 threads passive, {out_reps} repeats)", la0, loadavg()))
        if a.full:
            # The same at 1e5 particles (a snapshot ten times larger), with output only: the runs'
            # own account (summary.json output_cost) needs no run without output to compare with.
            big_sets = ["dx=0.00316", "time.max_steps=300"]
            big_every = 100 * mean_dt(run("scenes/square_droplet.json", ["dx=0.00316", "time.max_steps=10"] + NO_OUTPUT, 1, tmp,
                                          "out_probe_big"))
            la0 = loadavg()
            for threads, policy in ((1, None), (2, "passive")):
                outp_big.append(((threads, policy), [run("scenes/square_droplet.json", big_sets + [f"output.every={big_every:.6g}"], threads,
                                                         tmp, f"out_big_{threads}_{k}", policy) for k in range(2)]))
            loads.append(("output overhead runs, 1e5 particles (square droplet, 300 steps, 1 thread and 2 threads passive, 2 each)",
                          la0, loadavg()))

        # (c) scaling: the target case at N = 1e4, 1e5, 1e6: one thread, two threads as they come
        # (OMP_WAIT_POLICY unset) and two threads with OMP_WAIT_POLICY=passive. The step counts are
        # multiples of neighbours.reorder_every = 50, so the reorders are amortised as in a long run.
        # Long enough that the Verlet rebuilds (about one in 20 steps here, besides the reorders) are
        # amortised as in a run, not only the start-up transient: 50 steps at 1e5 held no rebuild.
        sizes = [(0.02, 100), (0.01, 100)] if a.quick else [(0.01, 1000), (0.00316, 400), (0.001, 100)]
        # --repeat N: every configuration of a size N times, the configurations interleaved (so a slow
        # spell of a shared machine does not fall on one of them only); the fastest run is kept and
        # every run's figure is reported beside it.
        for dx, ns in sizes:
            configs = []
            for threads, policy in CONFIGS:
                prev = [r for r in scal if r["threads"] == threads and r["policy"] == policy and r["s"].get("us_per_particle_step")]
                one = [r for r in scal if r["threads"] == 1 and prev and r["dx"] == prev[-1]["dx"]]
                if dx <= 0.001 and threads == 2 and policy is None and prev and one and \
                        prev[-1]["s"]["us_per_particle_step"] > 2 * one[0]["s"]["us_per_particle_step"]:
                    skipped.append(f"N = 1e6, 2 threads, OMP_WAIT_POLICY unset: skipped, because at N = {prev[-1]['s']['particles']} "
                                   f"it was {prev[-1]['s']['us_per_particle_step'] / one[0]['s']['us_per_particle_step']:.1f}x slower than "
                                   f"one thread (the run would take ~{ns * 1e6 * prev[-1]['s']['us_per_particle_step'] / 1e6 / 60:.0f} min)")
                    continue
                configs.append((threads, policy))
            runs = {c: [] for c in configs}
            for k in range(repeat):
                for threads, policy in configs:
                    log(f"scaling: static droplet csf h=1.3dx dx={dx} {ns} steps {cfg_label(threads, policy)}" +
                        (f", run {k + 1} of {repeat}" if repeat > 1 else ""))
                    runs[(threads, policy)].append(run("scenes/static_droplet.json", TARGET + [f"dx={dx}", f"time.max_steps={ns}"] + NO_OUTPUT,
                                                       threads, tmp, f"scal_{dx}_{threads}_{policy}_{k}", policy))
            for (threads, policy), got in runs.items():
                timed = [q for q in got if q.get("us_per_particle_step")]
                s = min(timed, key=lambda q: q["us_per_particle_step"]) if timed else got[0]
                s["_all_us"] = [q.get("us_per_particle_step") for q in got]
                scal.append(dict(dx=dx, threads=threads, policy=policy, s=s))
                for q in got:
                    loads.append((f"scaling run N={q.get('particles')} {cfg_label(threads, policy)}", *q["_load"]))

        # (d) the neighbour share of every scheme of BM_Step over whole runs (every Verlet build the
        # flow needed, the tuned skin, the reorders), one thread: the lightest scheme has the largest
        # share, and the scaling runs above are csf only.
        ns_dx, ns_steps = (0.01, 100) if a.quick else (0.00316, 200)
        log(f"neighbour share: every scheme, static droplet, dx={ns_dx}, {ns_steps} steps, one thread")
        la0 = loadavg()
        got = {sch: [] for sch in STEP_SCHEMES}
        for k in range(repeat):
            for sch in STEP_SCHEMES:
                got[sch].append(run("scenes/static_droplet.json", [f"scheme={sch}", "kernel=quintic_spline", "h_over_dx=1.3",
                                                                   "constants.p_b=0", f"dx={ns_dx}", f"time.max_steps={ns_steps}"] + NO_OUTPUT,
                                    1, tmp, f"nshare_{sch}_{k}"))
        for sch, rs in got.items():
            ok = [q for q in rs if q.get("loop_s") and q.get("timings_s")]
            if not ok:
                continue
            best = min(ok, key=lambda q: q["us_per_particle_step"])
            nshare.append(dict(scheme=sch, particles=best["particles"], steps=best["steps"], share=neighbour_share(best),
                               all=[neighbour_share(q) for q in ok], rebuilds=best.get("neighbour_rebuilds", 0),
                               cmd=best["_cmd"]))
        loads.append((f"neighbour share runs (every scheme, {ns_steps} steps, one thread)", la0, loadavg()))

        # Profile of the target case (perf, if installed): where a step goes, by function.
        if shutil.which("perf"):
            log("perf profile: target case, 1e4 particles, one thread")
            data = os.path.join(tmp, "perf.data")
            cmd = ["perf", "record", "-q", "-o", data, BIN, "run", "scenes/static_droplet.json", "--out", os.path.join(tmp, "prof"),
                   "--force", "--no-progress", "--threads", "1"] + sum([["--set", s] for s in TARGET + ["dx=0.01", "time.max_steps=300"] + NO_OUTPUT], [])
            la0 = loadavg()
            p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
            if p.returncode == 0:
                rep = subprocess.run(["perf", "report", "-i", data, "--no-children", "--stdio", "--sort", "symbol"],
                                     capture_output=True, text=True).stdout
                prof = []
                for line in rep.splitlines():
                    line = line.strip()
                    if line and line[0].isdigit() and "%" in line:
                        pct, rest = line.split("%", 1)
                        sym = re.split(r"\s{2,}", rest.split("]", 1)[-1].strip())[0]  # perf pads further columns
                        prof.append((float(pct), sym))
                prof = prof[:12]
                loads.append(("perf profile run", la0, loadavg()))

    la_end = loadavg()
    minutes = (time.time() - t_start) / 60
    others = others_share(cpu_start, cpu_account(), 60 * minutes)
    if not a.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        print("run folders kept in", tmp)
    return dict(quick=a.quick, full=a.full, repeat=repeat, m=m, la_start=la_start, la_end=la_end, minutes=minutes, loads=loads, steps_b=steps_b, nb_b=nb_b, sel_b=sel_b, reb_b=reb_b, bw_b=bw_b, alt_b=alt_b, size_b=size_b, bench_cmds=bench_cmds, bench_ctx=bench_ctx, mem=mem, outp=outp, outp_big=outp_big, scal=scal, nshare=nshare, skipped=skipped, prof=prof, out_every=out_every, others=others)


def add_measure_args(ap):
    """The options of a measurement (shared with perf_report.py, which measures first unless --from-json)."""
    ap.add_argument("--quick", action="store_true", help="smoke test: small sizes, figures not meaningful")
    ap.add_argument("--full", action="store_true", help="also the 1e6 and 3D Google Benchmark cases")
    ap.add_argument("--no-bench", action="store_true", help="skip meniscus_bench")
    ap.add_argument("--no-runs", action="store_true", help="skip the meniscus run measurements")
    ap.add_argument("--keep", action="store_true", help="keep the run folders (printed)")
    ap.add_argument("--repeat", type=int, default=1, metavar="N", help="run each scaling configuration N times, interleaved, "
                    "and keep the fastest (every run's figure is kept beside it)")


def measure_to(a, path):
    """measure(a), written to path; returns the raw figures."""
    for b in (BIN, BENCH):
        if not os.path.exists(b):
            sys.exit(f"{os.path.relpath(b, ROOT)} not found: build first (cmake --build build -j2 --target meniscus meniscus_bench)")
    raw = measure(a)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(raw, f, indent=1)
    return raw


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_measure_args(ap)
    ap.add_argument("--out", default=RAW_JSON, metavar="FILE", help="where the raw figures go (default build/perf_report.json)")
    a = ap.parse_args()
    measure_to(a, a.out)
    print(f"raw figures in {a.out}; render them with /usr/bin/python3 scripts/perf_report.py --from-json {a.out}")


if __name__ == "__main__":
    main()
