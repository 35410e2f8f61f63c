#!/usr/bin/python3
"""Renders docs/performance.md and docs/img/perf_*.png from the raw figures of scripts/perf_measure.py
(build/perf_report.json), comparing each figure with the targets of issue 6 and printing the
machine, compiler, flags, thread count, git revision and load average with them. Nothing in
performance.md is typed by hand.

    /usr/bin/python3 scripts/perf_report.py [--quick | --full] [--no-bench] [--no-runs] [--repeat N]
    /usr/bin/python3 scripts/perf_report.py --from-json build/perf_report.json

Without --from-json it measures first (perf_measure.py's options, same meaning) and keeps the raw
figures in build/perf_report.json. Needs Debian's matplotlib for the charts (apt-get install -y
python3-matplotlib; without it the tables are still written). The PySPH comparison is the JSON
written by `bash bench/compare_pysph.sh` (build/compare_pysph.json); run that first to include it.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from perf_measure import (CONFIGS, RAW_JSON, ROOT, add_measure_args, cfg_label, measure_to,  # noqa: E402
                          neighbour_share)

DOC = os.path.join(ROOT, "docs", "performance.md")
IMG = os.path.join(ROOT, "docs", "img")
PYSPH_JSON = os.path.join(ROOT, "build", "compare_pysph.json")
CONTENTION_JSON = os.path.join(ROOT, "build", "contention.json")

# The issue's targets.
T_US = 1.0        # us per particle-step, CSF static droplet, quintic, h = 1.3 dx, one thread
T_SPEEDUP = 1.8   # 2 threads / 1 thread at N >= 1e5
T_FLAT = 0.30     # cost flat within 30% from N = 1e4 to 1e6
T_NEIGH = 0.20    # neighbour search + periodic handling share of a step
T_OUTPUT = 0.05   # extra wall time with output every 100 steps
T_PYSPH = 10.0    # particle-steps per second over PySPH's



def contention_section(path):
    """Concurrent runs (issue 37) from the JSON of `bash bench/contention.sh`."""
    L = ["## Concurrent runs (`bench/contention.sh`)", ""]
    if not os.path.exists(path):
        return L + ["Not measured: run `bash bench/contention.sh`, then this script.", ""]
    c = json.load(open(path))
    env = ", ".join(f"{k}={v}" for k, v in c.get("env", {}).items()) or "none"
    L += [f"From `{c['command']}` ({c.get('date', '?')}, {c.get('cpu', '?')}, {c['cores']} cores, git {c.get('git_revision', '?')}; "
          f"OpenMP variables set by the caller: {env}). Each run is the static droplet at dx = 0.01 (10^4 particles) for "
          f"{c.get('steps', 300)} steps at the default thread count ({c['threads']}). Concurrent slowdown = wall time of two runs "
          "started together over the same two one after the other (done when <= 1.25); busy-core slowdown = us per "
          "particle-step beside `yes` pinned to one core over alone (done when <= 2). "
          f"The run beside the busy loop warned that the machine was busy: {'yes' if c.get('busy_warned') else 'no'}.", "",
          "| repeat | sequential s | concurrent s | concurrent slowdown | us/particle-step alone | beside a busy core | busy-core slowdown |",
          "|---|---|---|---|---|---|---|"]
    for i, r in enumerate(c["rows"]):
        L.append(f"| {i} | {r['sequential_s']:.3f} | {r['concurrent_s']:.3f} | {r['concurrent_slowdown']:.3f} | "
                 f"{r['us_alone']:.3f} | {r['us_beside_busy']:.3f} | {r['busy_slowdown']:.3f} |")
    L += ["", f"Median: concurrent slowdown {c['median_concurrent_slowdown']:.3f}, busy-core slowdown "
          f"{c['median_busy_slowdown']:.3f}, lone run {c['median_us_alone']:.3f} us/particle-step.", ""]
    for v in c.get("variants", []):
        L.append(f"- with {v['label']}: concurrent slowdown {v['median_concurrent_slowdown']:.3f}, busy-core slowdown "
                 f"{v['median_busy_slowdown']:.3f}, lone run {v['median_us_alone']:.3f} us/particle-step")
    if c.get("variants"):
        L.append("")
    return L


def splice_section(doc, lines):
    """Replace (or add before the load table) the section whose heading is lines[0] in the file doc."""
    text = open(doc).read().split("\n") if os.path.exists(doc) else []
    head = lines[0]
    if head in text:
        i = text.index(head)
        j = next((k for k in range(i + 1, len(text)) if text[k].startswith("## ")), len(text))
        text[i:j] = lines
    else:
        k = next((k for k, l in enumerate(text) if l.startswith("## Load average")), len(text))
        text[k:k] = lines
    open(doc, "w").write("\n".join(text).rstrip("\n") + "\n")


OTHERS_HEAVY = 0.1  # other processes' CPU, in cores on average, above which the report is flagged


def policy_label(policy):
    return f"OMP_WAIT_POLICY={policy}" if policy else "OMP_WAIT_POLICY unset"


def one_two(scal, policy):
    """(one-thread summary, two-thread summary with this OMP_WAIT_POLICY) of each size of the scaling
    runs, smallest N first."""
    out = []
    for dx in sorted({r["dx"] for r in scal}, reverse=True):
        one = next((r["s"] for r in scal if r["dx"] == dx and r["threads"] == 1), None)
        two = next((r["s"] for r in scal if r["dx"] == dx and r["threads"] == 2 and r["policy"] == policy), None)
        if one and two:
            out.append((one, two))
    return out


def output_costs(runs):
    """summary.json's output_cost of the runs that have one (raw figures before it: none)."""
    return [r["output_cost"] for r in runs if r.get("wall_s") and r.get("output_cost", {}).get("of_run_without") is not None]


def worst_output_cost(costs):
    """The largest of the runs' own output costs (None without any)."""
    return max((c["of_run_without"] for c in costs), default=None)


def output_costs_str(costs):
    """The worst of the runs' own output cost, with each run's."""
    return (f"{worst_output_cost(costs):+.1%} measured inside the runs (worst of {len(costs)}: " +
            ", ".join(f"{c['of_run_without']:+.1%}" for c in costs) + ")")


def output_cost_cols(c):
    """The output-overhead table's columns of one run's output_cost (blank cells without one)."""
    if not c or c.get("of_run_without") is None:
        return " | | | | "
    return (f"{c['in_loop_s']:.3g} | {c['overlap_steps']} | {c['overlap_excess_s']:+.3g} | {c['drain_s']:.3g} | "
            f"{c['of_run_without']:+.2%}")


def two_thread_parts(scal):
    """Markdown lines: each timed part of the scaling runs, one thread against two (OMP_WAIT_POLICY
    unset), at every size; where the two-thread speedup of the whole step is lost."""
    sizes = [(one["particles"], one, two) for one, two in one_two(scal, None)
             if one.get("timings_s") and two.get("timings_s") and one.get("loop_s")]
    if not sizes:
        return []
    big = sizes[-1][1]
    # Parts of at least 2% of the largest one-thread loop, biggest first (the loop row follows them).
    parts = [k for k in sorted(big["timings_s"], key=lambda k: -big["timings_s"][k])
             if k != "step" and big["timings_s"][k] >= 0.02 * big["loop_s"]]
    L = ["### Two-thread speedup by part", "",
         "The timers of summary.json (seconds over the whole loop) of the fastest one-thread run and the fastest "
         "two-thread run (OMP_WAIT_POLICY unset) above, for each part of at least 2% of the largest run's loop; "
         "'loop' is the whole. A part well below the loop's speedup is where the second thread's gain is lost; "
         "the runs are the fastest of each configuration, not a matched pair, so a part's ratio carries the run-to-run noise.", "",
         "| part | " + " | ".join(f"N={n}: 1 thread s / 2 threads s (speedup) | share (1 thread)" for n, _, _ in sizes) + " |",
         "|---" * (1 + 2 * len(sizes)) + "|"]

    def cell(a, b, loop1):
        if a is None or b is None:
            return " | "
        return f"{a:.3g} / {b:.3g} ({a / b:.2f}x) | {a / loop1:.1%}" if b > 0 else f"{a:.3g} / {b:.3g} | {a / loop1:.1%}"
    for k in parts:
        L.append(f"| {k} | " + " | ".join(cell(one["timings_s"].get(k), two["timings_s"].get(k), one["loop_s"])
                                         for _, one, two in sizes) + " |")
    L.append("| loop | " + " | ".join(cell(one["loop_s"], two["loop_s"], one["loop_s"]) for _, one, two in sizes) + " |")
    return L + [""]


def load_str(la):
    s = " / ".join(f"{v:.2f}" for v in la)
    return s  # no verdict here: the load counts this script's own runs (see cpu_account)


def fmt(v, p=3):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.{p}g}"
    return str(v)


def verdict(ok):
    return "n/a" if ok is None else ("**met**" if ok else "**not met**")


def stage_group(stage):
    if stage in ("density", "eos", "eos_smoothing"):
        return "density + EOS"
    if stage in ("eos_normal", "normal", "unit_normal", "unit_normal_delta"):
        return "normals"
    if stage in ("curvature", "max_delta", "modified_pressure"):
        return "curvature"
    if stage in ("forces", "tvf_stress"):
        return "forces"
    return "other stages"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_measure_args(ap)
    ap.add_argument("--from-json", metavar="FILE", help="render the raw figures of an earlier measurement "
                    "(build/perf_report.json) instead of measuring")
    ap.add_argument("--contention-only", action="store_true", help="rewrite only the concurrent-runs section of "
                    "docs/performance.md from build/contention.json (bash bench/contention.sh), measuring nothing")
    a = ap.parse_args()
    if a.contention_only:
        splice_section(DOC, contention_section(CONTENTION_JSON))
        print(f"wrote the concurrent-runs section of {os.path.relpath(DOC, ROOT)}")
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
        print("matplotlib not found: apt-get install -y python3-matplotlib (and run this with /usr/bin/python3); "
              "writing the tables without charts", file=sys.stderr)

    if a.from_json:
        with open(a.from_json) as f:
            raw = json.load(f)
        print(f"figures from {a.from_json} (measured {raw['m']['date']}); nothing measured now")
    else:
        raw = measure_to(a, RAW_JSON)
    a.quick, a.full = raw["quick"], raw["full"]
    m, la_start, la_end, minutes, loads = raw["m"], raw["la_start"], raw["la_end"], raw["minutes"], raw["loads"]
    steps_b, nb_b, bench_cmds, bench_ctx = raw["steps_b"], raw["nb_b"], raw["bench_cmds"], raw["bench_ctx"]
    others = raw["others"]  # None where /proc/stat could not be read
    loaded = bool(others) and (others["others"] > OTHERS_HEAVY or others["steal"] > OTHERS_HEAVY)
    why = (f"other processes took {others['others']:.2f} cores on average, the hypervisor's steal {others['steal']:.2f}, "
           f"above {OTHERS_HEAVY}") if others else ""
    sel_b, reb_b, bw_b, alt_b, size_b = raw["sel_b"], raw["reb_b"], raw["bw_b"], raw["alt_b"], raw["size_b"]
    for b in size_b:  # JSON keys are strings: back to particle counts, for their order
        b["us"] = {int(k): v for k, v in b["us"].items()}
        b["steps"] = {int(k): v for k, v in b["steps"].items()}
    # Two threads over one for each memory-bandwidth kernel, from the fastest repetition of each.
    bw_best = {}
    for b in bw_b:
        bw_best[(b["kind"], b["threads"])] = max(bw_best.get((b["kind"], b["threads"]), 0), b["gbs"])
    bw_ratio = {k: bw_best[(k, 2)] / bw_best[(k, 1)] for k, t in bw_best if t == 1 and (k, 2) in bw_best}
    bw_note = ("with two threads this machine's memory bandwidth rises " +
               ", ".join(f"{v:.2f}x ({k})" for k, v in sorted(bw_ratio.items())) +
               " (BM_MemoryBandwidth, fastest of 3): the most a pass that waits on memory can gain (the pair passes "
               "mostly read; the pair selection and the kernel fill write a stream, like the triad)") if bw_ratio else ""
    mem, outp, scal, skipped, prof, out_every = raw["mem"], raw["outp"], raw["scal"], raw["skipped"], raw["prof"], raw["out_every"]
    outp_big, nshare = raw["outp_big"], raw["nshare"]

    # ================================================================ figures
    targets = []  # (target, figure, verdict, note)

    repeat = raw["repeat"]  # scaling runs per configuration
    best_of = f"fastest of {repeat} interleaved runs each (every run in the scaling table)" if repeat > 1 else ""

    def notes(*parts):
        return "; ".join(p for p in parts if p)

    # 1. us per particle-step, target case, one thread.
    sc1 = [r for r in scal if r["threads"] == 1 and r["s"].get("status") == "completed"]
    if sc1:
        worst = max(r["s"]["us_per_particle_step"] for r in sc1)
        fig = ", ".join(f"{r['s']['us_per_particle_step']:.3g} (N={r['s']['particles']})" for r in sc1)
        la = max(max(r["s"]["_load"][0][0], r["s"]["_load"][1][0]) for r in sc1)
        targets.append((f"<= {T_US:g} us per particle-step, CSF static droplet, quintic, h = 1.3 dx, one thread (`meniscus run`)",
                        fig, verdict(worst <= T_US), notes(f"load {la:.2f}", best_of)))
    b1 = [b for b in steps_b if b["scheme"] == "csf" and b["threads"] == 1 and b["dim"] == 2]
    if b1:
        cpu_est = [b["us"] * b["cpu_over_real"] for b in b1 if b["cpu_over_real"]]
        targets.append(("the same in Google Benchmark (BM_Step, fixed dt, no health checks)",
                        ", ".join(f"{b['us']:.3g} (N={b['particles']})" for b in b1), verdict(max(b["us"] for b in b1) <= T_US),
                        ("by CPU time instead of wall time (what an idle core would give, roughly): " +
                         ", ".join(f"{v:.3g}" for v in cpu_est)) if cpu_est else ""))

    # 2. 2 threads / 1 thread at N >= 1e5.
    for policy in (None, "passive"):
        sp = [(one["particles"], one["us_per_particle_step"] / two["us_per_particle_step"]) for one, two in one_two(scal, policy)
              if one.get("us_per_particle_step") and two.get("us_per_particle_step")]
        sp_big = [(n, v) for n, v in sp if n >= 99000] or (sp[-1:] if a.quick else [])
        if sp_big:
            targets.append((f">= {T_SPEEDUP:g}x with 2 threads over 1 at N >= 1e5 (`meniscus run`, target case, "
                            f"{policy_label(policy)})",
                            ", ".join(f"{v:.2f}x (N={n})" for n, v in sp_big), verdict(min(v for _, v in sp_big) >= T_SPEEDUP),
                            notes("2 threads on a 2-core machine shared with other jobs" if loaded else "",
                                  best_of, bw_note)))
    # The same inside one process, where both thread counts see the same machine (BM_ThreadAlternation).
    alt_big = [b for b in alt_b if b["particles"] >= 99000] or (alt_b[-1:] if a.quick else [])
    if alt_big:
        targets.append((f">= {T_SPEEDUP:g}x with 2 threads over 1 at N >= 1e5 (Google Benchmark, target case, one and two "
                        "threads alternating in one process, OMP_WAIT_POLICY unset)",
                        ", ".join(f"{b['speedup']:.2f}x (N={b['particles']})" for b in alt_big),
                        verdict(min(b["speedup"] for b in alt_big) >= T_SPEEDUP),
                        notes("median over rounds of the ratio of neighbouring segments (" +
                              "; ".join(f"N={b['particles']}: {b['rounds']} rounds, {b['lo']:.2f}x-{b['hi']:.2f}x" for b in alt_big) +
                              f"), {alt_big[0]['steps']} steps per segment, each opening with the runner's reorder (or its check) as in a run; see "
                              "'Two threads against one in one process'", bw_note)))
    for policy in (None, "passive"):
        bsp = {}
        for b in steps_b:
            if b["dim"] == 2 and b["particles"] >= 99000 and (b["threads"] == 1 or b["policy"] == policy):
                bsp.setdefault((b["scheme"], b["particles"]), {})[b["threads"]] = b["us"]
        bsp = {k: v[1] / v[2] for k, v in bsp.items() if 1 in v and 2 in v}
        if bsp:
            # --full adds 1e6: each figure then names its N (raw figures from before every scheme ran
            # at 1e6 name the two that did).
            several = len({n for _, n in bsp}) > 1
            at = "every scheme at 1e5"
            if several:
                big = sorted({s for s, n in bsp if n > 200000})
                at += " and 1e6" if set(big) >= {s for s, _ in bsp} else ", " + ", ".join(big) + " at 1e6"
            by_size = sorted(bsp.items(), key=lambda kv: (kv[0][1], kv[0][0]))
            targets.append((f"the same in Google Benchmark, {at} (two threads, {policy_label(policy)})",
                            ", ".join(f"{s} {v:.2f}x" + (f" (N={n})" if several else "") for (s, n), v in by_size),
                            verdict(min(bsp.values()) >= T_SPEEDUP), bw_note))

    # 3. flat cost from 1e4 to 1e6.
    for threads, policy in CONFIGS:
        rs = [r["s"] for r in scal if r["threads"] == threads and r["policy"] == policy and r["s"].get("us_per_particle_step")]
        if len(rs) >= 2:
            us = [r["us_per_particle_step"] for r in rs]
            spread = max(us) / min(us) - 1
            targets.append((f"cost flat within {T_FLAT:.0%} from N = 1e4 to 1e6 ({cfg_label(threads, policy)}, `meniscus run`)",
                            " -> ".join(f"{u:.3g}" for u in us) + f" us (max/min - 1 = {spread:.0%})",
                            verdict(spread <= T_FLAT), f"N = {rs[0]['particles']} .. {rs[-1]['particles']}"))

    # The same inside one process, the sizes in turn within seconds of each other (BM_SizeAlternation).
    for b in size_b:
        us = sorted(b["us"].items())
        targets.append((f"cost flat within {T_FLAT:.0%} from N = 1e4 to 1e6 (Google Benchmark, target case, the three sizes "
                        f"alternating in one process, {cfg_label(b['threads'], None)})",
                        " -> ".join(f"{u:.3g}" for _, u in us) + f" us (median spread of the rounds {b['spread']:.0%})",
                        verdict(b["spread"] <= T_FLAT),
                        f"N = {us[0][0]} .. {us[-1][0]}; {b['rounds']} rounds, spreads {b['lo']:.0%}-{b['hi']:.0%}; a round's "
                        "spread is its slowest size's cost over its fastest's, less 1; see 'The cost against N in one process'"))

    # 4. neighbour share.
    nsh = [b for b in steps_b if b["dim"] == 2 and b["threads"] == 1]
    if nsh:
        csf = [b for b in nsh if b["scheme"] == "csf"]
        worst = max(b["shares"].get("neighbours", 0) for b in nsh)
        targets.append((f"neighbour search + periodic handling <= {T_NEIGH:.0%} of a step (Google Benchmark, one thread)",
                        ", ".join(f"csf {b['shares']['neighbours']:.0%} (N={b['particles']})" for b in csf) +
                        f"; worst over schemes {worst:.0%}", verdict(worst <= T_NEIGH),
                        "Verlet list build + pair selection + Morton reorder (periodic images are handled inside them; "
                        "position wrapping is in 'other'); the timed loop is short (12 steps at 1e5) and may hold no Verlet "
                        "rebuild at all, so the `meniscus run` row below, over whole runs, is the fuller figure"))
    # 3D (--full): about 250 pairs per particle, and a full build scans 27 cells.
    nsh3 = [b for b in steps_b if b["dim"] == 3 and b["threads"] == 1]
    if nsh3:
        targets.append(("the same in 3D (Google Benchmark, one thread)",
                        ", ".join(f"{b['scheme']} {b['shares'].get('neighbours', 0):.0%} (N={b['particles']})"
                                  for b in sorted(nsh3, key=lambda b: b["scheme"])),
                        verdict(max(b["shares"].get("neighbours", 0) for b in nsh3) <= T_NEIGH),
                        "as above; the full builds scan 27 cells per particle (see the Verlet rebuild table)"))

    # 4b. the same share in real runs: the scaling runs' own timers (every rebuild the flow needed,
    # amortised over the run, unlike the benchmark's short timed loop).
    ins = [r["s"] for r in scal if r["threads"] == 1 and r["s"].get("timings_s") and r["s"].get("loop_s")]
    if ins:
        shares = [(r["particles"], neighbour_share(r),
                   r.get("neighbour_rebuilds", 0), r.get("steps", 0), r.get("reorders"), r.get("reorders_skipped")) for r in ins]
        targets.append((f"neighbour search + periodic handling <= {T_NEIGH:.0%} of a step (`meniscus run`, target case, one thread)",
                        ", ".join(f"csf {v:.1%} (N={n})" for n, v, *_ in shares), verdict(max(v for _, v, *_ in shares) <= T_NEIGH),
                        "summary.json (timings_s.neighbours + timings_s.reorder) / loop_s of the scaling runs: Verlet builds (" +
                        ", ".join(f"{nb} in {st} steps" for _, _, nb, st, *_ in shares) + ") + pair selection every step + the reorders (" +
                        ", ".join(f"{ro} done and {rs} skipped" if ro is not None else "not counted" for *_, ro, rs in shares) + ")"))
    # 4c. every scheme of BM_Step over whole runs (the lightest scheme has the largest share).
    if nshare:
        worst = max(nshare, key=lambda b: b["share"])
        runs_each = max(len(b["all"]) for b in nshare)
        targets.append((f"neighbour search + periodic handling <= {T_NEIGH:.0%} of a step (`meniscus run`, every scheme, "
                        f"static droplet, N={worst['particles']}, one thread)",
                        ", ".join(f"{b['scheme']} {b['share']:.1%}" for b in sorted(nshare, key=lambda b: -b["share"])),
                        verdict(worst["share"] <= T_NEIGH),
                        f"as the row above, over runs of {worst['steps']} steps with the tuned skin (Verlet builds: " +
                        ", ".join(f"{b['scheme']} {b['rebuilds']}" for b in nshare) + ")" +
                        (f"; the fastest of {runs_each} interleaved runs of each scheme, every run's "
                         "share: " + "; ".join(f"{b['scheme']} " + " / ".join(f"{v:.1%}" for v in b["all"]) for b in nshare)
                         if runs_each > 1 else "") +
                        f"; command: `{worst['cmd']}` with each scheme"))

    # 5. output overhead.
    ov = []
    for (threads, policy), res in outp:
        none = min((r for r in res["none"] if r.get("wall_s")), key=lambda r: r["wall_s"], default=None)
        every = min((r for r in res["every100"] if r.get("wall_s")), key=lambda r: r["wall_s"], default=None)
        if none and every:
            by_kind = [[r["wall_s"] for r in res[k] if r.get("wall_s")] for k in ("none", "every100")]
            walls = by_kind[0] + by_kind[1]
            # The noise of one kind: how far apart runs of the same configuration came out.
            within = max(max(w) / min(w) - 1 for w in by_kind if w)
            # summary.json's output_cost of every run with output: output's own time in the loop, the
            # excess of the steps beside a background write over the quiet steps just before them,
            # and the wait for the last file, over the run without them. Measured inside each run, it
            # does not carry the run-to-run noise of the wall times.
            costs = output_costs(res["every100"])
            ov.append(dict(threads=threads, policy=policy, none=none, every=every, extra=every["wall_s"] / none["wall_s"] - 1,
                           spread=max(walls) / min(walls) - 1, within=within, runs=len(walls),
                           timer=every["timings_s"].get("output", 0) / every["loop_s"], outputs=every["_series_rows"],
                           costs=costs, direct=worst_output_cost(costs)))
    for o in ov:
        # Runs of one configuration further apart than the target itself, and a difference inside
        # that: these runs cannot tell whether the target holds (either verdict would be the noise's).
        unresolved = o["within"] > T_OUTPUT and abs(o["extra"]) < o["within"]
        direct = o["direct"]
        if direct is not None:
            # The measured cost inside the runs decides; the wall-time difference is shown beside it.
            judged = verdict(direct <= T_OUTPUT)
            shown = output_costs_str(o["costs"]) + f"; wall time {o['extra']:+.1%} (best run of each kind)"
        else:
            judged = "**not resolved** (noise)" if unresolved else verdict(o["extra"] <= T_OUTPUT)
            shown = f"{o['extra']:+.1%} (output timer: {o['timer']:.1%} of the loop)"
        targets.append((f"output every 100 steps <= {T_OUTPUT:.0%} extra wall time ({cfg_label(o['threads'], o['policy'])})",
                        shown, judged,
                        f"square droplet, {o['none']['particles']} particles, {o['every']['steps']} steps, {o['outputs']} outputs incl. t = 0; "
                        f"spread of the {o['runs']} runs (max/min - 1): {o['spread']:.0%}" +
                        (", larger than the difference: noise" if o["spread"] > abs(o["extra"]) and not unresolved else "") +
                        f"; runs of one configuration up to {o['within']:.0%} apart" +
                        (f", more than the {T_OUTPUT:.0%} judged, so the wall times do not decide it" if unresolved else "") +
                        ("; the output timer (the step loop's own time in output: snapshot copy and metrics; the files are "
                         "written by a background thread) is the direct figure" if unresolved and direct is None else "") +
                        ("; the figure judged is summary.json's `output_cost.of_run_without`: the output timer (snapshot copy, "
                         "metrics, healthy-state copy) + the steps beside a background write (and the 2 after each output) over "
                         "the median of the 15 quiet steps before them + the wait for the last file, over the run's time "
                         "without them" if direct is not None else "")))

    big_ov = []
    for (threads, policy), runs in outp_big:
        costs = output_costs(runs)
        if costs:
            big_ov.append(dict(threads=threads, policy=policy, runs=runs, costs=costs, worst=worst_output_cost(costs)))
    for o in big_ov:
        r0 = o["runs"][0]
        targets.append((f"the same at {r0.get('particles')} particles ({cfg_label(o['threads'], o['policy'])})",
                        output_costs_str(o["costs"]), verdict(o["worst"] <= T_OUTPUT),
                        f"square droplet, {r0.get('steps')} steps, {r0.get('_series_rows')} outputs incl. t = 0; summary.json's "
                        "`output_cost.of_run_without`, as above (no runs without output needed)"))

    # 6. PySPH.
    py = None
    if os.path.exists(PYSPH_JSON):
        py = json.load(open(PYSPH_JSON))
        rows = [r for r in py.get("rows", []) if r["code"] == "Meniscus" and r.get("ratio")]
        if rows:
            # Judged on the configurations PySPH's example runs (h = 1.3 dx); the scene's own h = 1.5 dx has
            # (1.5/1.3)^2 = 1.33x the pairs and is shown for information.
            same = [r for r in rows if "1.3" in r["scene"]] or rows
            worst = min(r["ratio"] for r in same)
            targets.append((f">= {T_PYSPH:g}x PySPH's particle-steps per second (one thread, 6400 particles; judged at PySPH's h = 1.3 dx)",
                            ", ".join(f"{r['ratio']:.1f}x ({r['scene'].split(' (')[0].split('/')[-1]}"
                                      f"{', h = 1.3 dx' if '1.3' in r['scene'] else ''})" for r in rows),
                            verdict(worst >= T_PYSPH), f"bench/compare_pysph.sh, {py['date']}, load {py['load_start']} -> {py['load_end']}"))
        elif py.get("pysph_error"):
            targets.append((f">= {T_PYSPH:g}x PySPH", "PySPH did not run", "n/a", py["pysph_error"][:200]))
    else:
        targets.append((f">= {T_PYSPH:g}x PySPH", "not measured", "n/a", "run `bash bench/compare_pysph.sh` first"))

    # ================================================================ charts
    charts = []
    if plt is not None:
        os.makedirs(IMG, exist_ok=True)
        fig, ax = plt.subplots(figsize=(10, 5))
        cmap = plt.get_cmap("tab10")
        names = sorted({b["scheme"] for b in steps_b if b["dim"] == 2})
        pol2 = None  # two threads as a user gets them (OMP_WAIT_POLICY unset)
        for i, s in enumerate(names):
            for threads, ls in ((1, "-"), (2, "--")):
                pts = sorted((b["particles"], b["us"]) for b in steps_b if b["dim"] == 2 and b["scheme"] == s and b["threads"] == threads
                             and (threads == 1 or b["policy"] == pol2))
                if pts:
                    ax.plot(*zip(*pts), ls, marker="o", ms=3, lw=1, color=cmap(i % 10),
                            label=f"bench {s}, {threads}t" + (f" {pol2}" if threads == 2 and pol2 else ""))
        for (threads, policy), ls, col in zip(CONFIGS, ("-", "--", ":"), ("black", "dimgray", "black")):
            pts = sorted((r["s"]["particles"], r["s"]["us_per_particle_step"]) for r in scal
                         if r["threads"] == threads and r["policy"] == policy and r["s"].get("us_per_particle_step"))
            if pts:
                ax.plot(*zip(*pts), ls, marker="s", ms=6, lw=2.5, color=col,
                        label=f"meniscus run, csf target case, {threads}t" + (f" {policy}" if policy else ""))
        ax.axhline(T_US, color="red", lw=1, ls=":", label=f"target {T_US:g} us (one thread)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("particles (2D)")
        ax.set_ylabel("us per particle-step (wall)")
        ax.set_title(f"Cost per particle-step ({m['cpu']}, load {la_start[0]:.1f}-{la_end[0]:.1f})", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        fig.tight_layout()
        fig.savefig(os.path.join(IMG, "perf_scaling.png"), dpi=110)
        plt.close(fig)
        charts.append("perf_scaling.png")

        bars = []  # (label, {part: share})
        nbig = max((b["particles"] for b in steps_b if b["dim"] == 2 and b["threads"] == 1), default=None)
        for b in sorted((b for b in steps_b if b["dim"] == 2 and b["threads"] == 1 and b["particles"] == nbig), key=lambda b: b["scheme"]):
            parts = {"neighbours": b["shares"].get("neighbours", 0), "kernel": b["shares"].get("kernel", 0)}
            for k, v in b["shares"].items():
                if k.startswith("stage:"):
                    g = stage_group(k[6:])
                    parts[g] = parts.get(g, 0) + v
            parts["other (integrator, wrap)"] = b["shares"].get("other", 0)
            bars.append((b["scheme"], parts))
        for o in ov:
            e = o["every"]
            t = e["timings_s"]
            loop = e["loop_s"]
            parts = {"step (all of the above)": t.get("step", 0) / loop, "output": t.get("output", 0) / loop}
            parts["health checks, totals"] = max(0.0, 1 - sum(parts.values()))
            bars.append((f"run + output/100 steps, {o['threads']}t" + (f" {o['policy']}" if o["policy"] else ""), parts))
        if bars:
            order = ["neighbours", "kernel", "density + EOS", "normals", "curvature", "forces", "other stages",
                     "other (integrator, wrap)", "step (all of the above)", "output", "health checks, totals"]
            colours = dict(zip(order, ["#d62728", "#ff7f0e", "#1f77b4", "#17becf", "#9467bd", "#2ca02c", "#8c564b",
                                       "#7f7f7f", "#bcbd22", "#e377c2", "#c7c7c7"]))
            fig, ax = plt.subplots(figsize=(max(7.5, 1.1 * len(bars)), 5))
            bottom = [0.0] * len(bars)
            for part in order:
                vals = [p.get(part, 0) for _, p in bars]
                if any(vals):
                    ax.bar(range(len(bars)), vals, bottom=bottom, color=colours[part], label=part)
                    bottom = [x + y for x, y in zip(bottom, vals)]
            ax.axhline(T_NEIGH, color="red", lw=1, ls=":", label=f"neighbour target {T_NEIGH:.0%}")
            ax.set_xticks(range(len(bars)))
            ax.set_xticklabels([l for l, _ in bars], fontsize=7, rotation=25, ha="right")
            ax.set_ylabel("share of the step wall time (one thread)")
            ax.set_ylim(0, 1.05)
            ax.set_title(f"Where a step goes: schemes = Google Benchmark BM_Step, N = {nbig}, one thread; "
                         f"last bars = square droplet `meniscus run`", fontsize=8)
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
            fig.tight_layout()
            fig.savefig(os.path.join(IMG, "perf_breakdown.png"), dpi=110)
            plt.close(fig)
            charts.append("perf_breakdown.png")

    # ================================================================ document
    L = ["# Performance", "",
         "Generated by `/usr/bin/python3 scripts/perf_report.py" + (" --quick" if a.quick else "") + (" --full" if a.full else "") +
         (f" --repeat {repeat}" if repeat > 1 else "") + "`" +
         " — do not edit by hand. The PySPH section comes from `bash bench/compare_pysph.sh` (build/compare_pysph.json).", "",
         f"- date: {m['date']} ({minutes:.1f} minutes of measurements)",
         f"- machine: {m['cpu']}, {m['cpus']} logical CPUs ({m['threads_per_core']} thread(s) per core), {m['mem']}; {m['os']}",
         f"- compiler: `{m['cxx']}` ({m['cxx_version']}); CMAKE_BUILD_TYPE={m['build_type']}, "
         f"CMAKE_CXX_FLAGS_RELEASE=`{m['flags_release']}`, CMAKE_CXX_FLAGS=`{m['flags'] or '(empty)'}`, "
         f"MENISCUS_NATIVE={m['native']}" + (" (-march=native)" if m["native"] == "ON" else "") +
         f"; project options `{m['project_opts']}`" + (f"; per file: {m['file_opts']}" if m.get("file_opts") else ""),
         f"- git revision of the source tree (HEAD; summary.json's `git_revision` reads the same file at run time): {m['rev']}",
         "- binaries measured, by build time: " + (", ".join(f"{k} {v}" for k, v in m["binaries"].items()) or "unknown"),
         f"- load average (1 / 5 / 15 min) at start: {load_str(la_start)}; at end: {load_str(la_end)}",
         f"- threads: stated with every figure (OpenMP, `--threads N` / `omp_set_num_threads`)", ""]
    if others:
        L[-1:-1] = [f"- CPU time of other processes during the measurements (/proc/stat's busy time less this script's and its "
                    f"runs' own): {others['others']:.3f} cores on average; the hypervisor's steal: {others['steal']:.3f} cores"]
    if loaded:
        L += [f"**The machine was loaded during these measurements** ({why}). Wall-clock figures are then inflated and noisy, "
              "two-thread figures most of all (a second thread competes with other jobs for the second core); shares "
              "of a step are less affected. Re-run on an idle machine for figures to quote.", ""]
    if a.quick:
        L += ["**--quick run: reduced sizes; the figures below are not meaningful.**", ""]

    L += ["## Targets (issue 6)", "", "| target | measured | verdict | conditions |", "|---|---|---|---|"]
    L += [f"| {t} | {f} | {v} | {n} |" for t, f, v, n in targets]
    L += [""]

    if scal:
        L += ["## Scaling: the target case with `meniscus run`", "",
              "CSF on `scenes/static_droplet.json`, quintic spline, h = 1.3 dx, no output files; `us_per_particle_step` of "
              "summary.json (loop wall time / (particles x steps)). Step counts are multiples of the Morton-reorder cadence "
              "(50), so the reorder steps are amortised as in a long run." +
              (f" Each configuration ran {repeat} times, the configurations of a size "
               "interleaved; the row is the fastest run (the one whose loop s, RSS, load and speedup are shown), and 'every run' "
               "lists them all, in order." if repeat > 1 else ""), "",
              "OMP_WAIT_POLICY unset is libgomp's default (spin for a while, then sleep); `passive` makes waiting threads sleep "
              "at once, which matters when the cores are shared with other jobs.", "",
              "| particles | threads | OMP_WAIT_POLICY | steps | loop s | us/particle-step | every run, us | speedup over 1 thread | peak RSS MB | load before / after | command |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in scal:
            s = r["s"]
            one = next((q["s"] for q in scal if q["dx"] == r["dx"] and q["threads"] == 1), None)
            spd = one["us_per_particle_step"] / s["us_per_particle_step"] if r["threads"] == 2 and one and s.get("us_per_particle_step") else None
            every = " / ".join(fmt(u) if u else "failed" for u in (s.get("_all_us") or [s.get("us_per_particle_step")]))
            L.append(f"| {s.get('particles')} | {r['threads']} | {r['policy'] or 'unset'} | {s.get('steps')} | {fmt(s.get('loop_s'))} | {fmt(s.get('us_per_particle_step'))} | {every} | "
                     f"{fmt(spd) + 'x' if spd else ''} | {s['_rss_bytes'] / 1e6:.0f} | {s['_load'][0][0]:.2f} / {s['_load'][1][0]:.2f} | `{s['_cmd']}` |")
        L += [""] + [f"- {x}" for x in skipped] + ([""] if skipped else [])
        L += two_thread_parts(scal)
    if alt_b:
        cmd = next((c for w, c, _, _ in bench_cmds if w.startswith("two-thread speedup")), "")
        L += ["### Two threads against one in one process (Google Benchmark `BM_ThreadAlternation`)", "",
              "The target case as in `BM_Step` (csf, static droplet, quintic, h = 1.3 dx, fixed dt), run in segments of "
              "reorder_every steps, each opening with a reorder as a run does, alternately on one and two threads "
              "(OMP_WAIT_POLICY unset) on the same evolving state: a run's results do not depend on the thread count, bit "
              "for bit. Separate runs of this shared machine differ by more than the 1.8x is judged to; segments next to "
              "each other see the same machine. A round is one segment on each thread count (the order swapped every "
              "round); the speedup is the median of the rounds' ratios, with their range. "
              f"Command: `{cmd}`.", "",
              "| particles | rounds | steps per segment | us/particle-step, 1 thread (median) | 2 threads (median) | speedup (median of rounds) | rounds' range | wall s |",
              "|---|---|---|---|---|---|---|---|"]
        for b in alt_b:
            L.append(f"| {b['particles']} | {b['rounds']} | {b['steps']} | {b['us1']:.3g} | {b['us2']:.3g} | {b['speedup']:.2f}x | "
                     f"{b['lo']:.2f}x-{b['hi']:.2f}x | {b['wall_s']:.3g} |")
        L += [""]
        with_parts = [b for b in alt_b if b.get("parts")]
        if with_parts:
            names = sorted({k for b in with_parts for k in b["parts"]}, key=lambda k: -(with_parts[-1]["parts"].get(k, (0, 0))[0] or 0))
            L += ["Each timer of the same segments (summary.json's parts; at least 1% of the one-thread segments), paired the same "
                  "way: its share of the one-thread segments and its own two-thread speedup (medians over the rounds). In the "
                  "fused 2D kernel fill the kernel timer is thread 0's.", "",
                  "| part | " + " | ".join(f"N={b['particles']}: share (1 thread) | speedup" for b in with_parts) + " |",
                  "|---" * (1 + 2 * len(with_parts)) + "|"]
            for k in names:
                cells = []
                for b in with_parts:
                    sh, sp = b["parts"].get(k, (None, None))
                    cells.append(f"{sh:.1%} | {sp:.2f}x" if sh is not None and sp is not None else " | ")
                L.append(f"| {k} | " + " | ".join(cells) + " |")
            L.append("| whole segment | " + " | ".join(f"100% | {b['speedup']:.2f}x" for b in with_parts) + " |")
            L += [""]
    if size_b:
        cmd = next((c for w, c, _, _ in bench_cmds if w.startswith("flat cost")), "")
        ns = sorted({n for b in size_b for n in b["us"]})
        L += ["### The cost against N in one process (Google Benchmark `BM_SizeAlternation`)", "",
              "The target case as in `BM_Step` (csf, static droplet, quintic, h = 1.3 dx, fixed dt) at the three sizes, each "
              "its own evolving simulation, run in turn in segments of about 1e7 particle-steps, so that the sizes see the same "
              "machine within seconds of each other (separate runs minutes apart, as in the table above, differ by up to 2x on "
              "this shared machine). Each simulation reorders (or checks its order) every reorder_every of its own steps, as a "
              "run does. A round is one segment of each size (their order rotated every round); its spread is its slowest "
              "size's cost over its fastest's, less 1; the figure is the median of the rounds' spreads. "
              f"Command: `{cmd}`.", "",
              "| threads | rounds | " + " | ".join(f"N={n}: steps per segment | us/particle-step (median)" for n in ns) +
              " | spread (median of rounds) | rounds' range | wall s |",
              "|---" * (5 + 2 * len(ns)) + "|"]
        for b in size_b:
            L.append(f"| {b['threads']} | {b['rounds']} | " +
                     " | ".join(f"{b['steps'].get(n, '')} | {fmt(b['us'].get(n))}" for n in ns) +
                     f" | {b['spread']:.0%} | {b['lo']:.0%}-{b['hi']:.0%} | {b['wall_s']:.3g} |")
        L += [""]
    if charts:
        L += ["![us per particle-step against N](img/perf_scaling.png)", ""]

    if steps_b:
        L += ["## Full step per scheme (Google Benchmark `BM_Step`)", "",
              "Static droplet R = 0.25 in a periodic unit box, quintic spline, h = 1.3 dx, fixed dt (half the stable one), no "
              "health checks or output. us/particle-step is amortised over the reorder cadence: the plain steps of the timed "
              "loop plus one reorder step in every 50, measured separately. The reorder step is the runner's: the Morton sort "
              "and a full neighbour build if the particles have left their cells' runs (more extra runs than "
              "neighbours.reorder_tolerance of the particles, 1% by default), else only that check (marked *: the static "
              "droplet had stayed in order since the warm-up's reorder). "
              "cpu/real < 1 on one thread means the process waited for a core (load); *by CPU time* = us/particle-step x "
              "cpu/real (one thread only), roughly what an idle core would give. Shares are of the amortised step "
              "wall time. Two-thread cases ran twice, with OMP_WAIT_POLICY unset (libgomp's default, what a user gets) "
              "and with `passive` (see the scaling section); cpu/real is then the main thread's CPU time over wall time, "
              "so below 1 it shows the main thread waiting for the other (or, passive, for it to wake).", ""]
        L += [f"Commands (load before / after): " + "; ".join(f"`{c}` ({l0[0]:.2f} / {l1[0]:.2f})" for _, c, l0, l1 in bench_cmds), ""]
        L += ["| dim | scheme | particles | threads | OMP_WAIT_POLICY | iterations | us/particle-step | plain step | reorder step | by CPU time | "
              "pairs/particle | bytes/particle | neighbours | kernel | other | cpu/real |", "|---" * 16 + "|"]
        for b in sorted(steps_b, key=lambda b: (b["dim"], b["particles"], b["threads"], b["policy"] or "", b["scheme"])):
            sh_ = b["shares"]
            L.append(f"| {b['dim']} | {b['scheme']} | {b['particles']} | {b['threads']} | {b['policy'] or ('unset' if b['threads'] > 1 else '')} | "
                     f"{b['iterations']} | {b['us']:.3g} | "
                     f"{fmt(b['us_plain'])} | {fmt(b['us_reorder'])}{'' if b.get('reordered', 1) else '*'} | "
                     f"{fmt(b['us'] * b['cpu_over_real']) if b['threads'] == 1 and b['cpu_over_real'] else ''} | {fmt(b['pairs'])} | {b['bytes']:.0f} | "
                     f"{sh_.get('neighbours', 0):.0%} | {sh_.get('kernel', 0):.0%} | {sh_.get('other', 0):.0%} | "
                     f"{fmt(b['cpu_over_real'], 2)} |")
        L += [""]
        # Stage shares.
        L += ["### Share of the step by part (one thread)", "",
              "| scheme | particles | " + " | ".join(["neighbours", "kernel", "stages (share each)", "other"]) + " |", "|---|---|---|---|---|---|"]
        for b in sorted((b for b in steps_b if b["threads"] == 1), key=lambda b: (b["dim"], b["particles"], b["scheme"])):
            st = ", ".join(f"{k[6:]} {v:.0%}" for k, v in b["shares"].items() if k.startswith("stage:"))
            L.append(f"| {b['scheme']}{' (3D)' if b['dim'] == 3 else ''} | {b['particles']} | {b['shares'].get('neighbours', 0):.0%} | "
                     f"{b['shares'].get('kernel', 0):.0%} | {st} | {b['shares'].get('other', 0):.0%} |")
        L += [""]
        if "perf_breakdown.png" in charts:
            L += ["![share of the step by part](img/perf_breakdown.png)", ""]
        if bench_ctx:
            L += [f"Google Benchmark context: {bench_ctx.get('num_cpus')} CPUs at {bench_ctx.get('mhz_per_cpu')} MHz, "
                  f"CPU scaling {'on' if bench_ctx.get('cpu_scaling_enabled') else 'off'}; its `library_build_type: "
                  f"{bench_ctx.get('library_build_type')}` is Debian's libbenchmark, not Meniscus (built {m['build_type']}).", ""]

    if bw_b:
        L += ["## Memory bandwidth of this machine (Google Benchmark `BM_MemoryBandwidth`)", "",
              "The ceiling of every pass that streams the pair arrays (j, r, w, f: tens of MB at 1e5 particles, far beyond the "
              "caches). *read*: a dot product of two 128 MB arrays; *triad*: STREAM's c = a + s b (bytes counted as STREAM does, "
              "two reads and a write, without the write-allocate read). Three repetitions of each; the ratio is of the fastest.", "",
              "| kernel | one thread, GB/s | two threads, GB/s | two over one |", "|---|---|---|---|"]
        for k in sorted({b["kind"] for b in bw_b}):
            g = {t: sorted((b["gbs"] for b in bw_b if b["kind"] == k and b["threads"] == t), reverse=True) for t in (1, 2)}
            L.append(f"| {k} | {' / '.join(f'{v:.1f}' for v in g[1])} | {' / '.join(f'{v:.1f}' for v in g[2])} | "
                     f"{f'{bw_ratio[k]:.2f}x' if k in bw_ratio else ''} |")
        L += [""]

    def table(title, intro, cols, rows):
        # A Google Benchmark section: heading, what was measured, one row per case.
        return ([f"## {title}", "", intro, "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)] +
                ["| " + " | ".join(r) + " |" for r in rows] + [""])

    if nb_b:
        L += table("Neighbour list build (Google Benchmark `BM_NeighbourBuild`, one thread)",
                   "Jittered lattice in a periodic unit box, support radius 3 x 1.3 dx (no Verlet skin), Morton-sorted input.",
                   ["dim", "particles", "distribution", "neighbours/particle", "ns per particle"],
                   [(str(b["dim"]), str(b["particles"]), "droplet" if b["droplet"] else "uniform", f"{b['neighbours']:.1f}", f"{b['ns']:.0f}")
                    for b in nb_b])

    if sel_b:
        L += table("Pair selection (Google Benchmark `BM_NeighbourSelect`, one thread)",
                   "What a step pays between full builds: the pairs inside the support (3 x 1.3 dx) selected from a j-only Verlet "
                   "list built with the given skin, on a jittered (disordered) lattice in a periodic unit box.",
                   ["dim", "particles", "skin", "candidates/particle", "neighbours/particle", "ns per particle"],
                   [(str(b["dim"]), str(b["particles"]), f"{b['skin']:.2f}", f"{b['candidates']:.1f}", f"{b['neighbours']:.1f}", f"{b['ns']:.0f}")
                    for b in sel_b])

    if reb_b:
        L += table("Verlet rebuild between reorders (Google Benchmark `BM_VerletRebuild`, one thread)",
                   "What a run's full build costs: particles in Morton order of the reordering grid (cells of 1.15 support radii), "
                   "then each moved by up to the given fraction of dx along every axis, and the j-only Verlet list (4% skin) built on "
                   "that grid. Unmoved, every row comes out sorted; a moved particle that changed cells puts its rows out of order, "
                   "and they are sorted back.",
                   ["dim", "particles", "moved, dx", "candidates/particle", "ns per particle"],
                   [(str(b["dim"]), str(b["particles"]), f"{b['moved']:.2f}", f"{b['candidates']:.1f}", f"{b['ns']:.0f}") for b in reb_b])

    if mem:
        L += ["## Memory per particle by scheme", "",
              "`scenes/static_droplet.json` with `--set scheme=S --set h_over_dx=1.3 --set constants.p_b=0 --set time.max_steps=3`, "
              "one thread, no output. *summary* = `bytes_per_particle` of summary.json (the particle columns plus the neighbour "
              "list with its per-pair kernel values, by capacity); *RSS/particle* = peak resident set of the process "
              "(getrusage of the child) / particles at the larger size; *marginal* = (RSS(big) - RSS(small)) / "
              "(N(big) - N(small)), which removes the fixed cost of the executable and libraries. Fields beyond wcsph: the columns "
              "a scheme adds (a scheme gets only the columns its plugins declare). A scheme with walls runs on the first scene "
              "that names it (given beside it; the droplet has no walls), with that scene's constants instead of p_b = 0.", "",
              "| scheme | fields | fields beyond wcsph | summary B/particle (small / big) | summary - wcsph | RSS/particle (big) | marginal B/particle | N small / big |",
              "|---|---|---|---|---|---|---|---|"]
        base = next((set(r["big"].get("fields", [])) for s, r in mem if s == "wcsph"), set())
        base_b = next((r["big"].get("bytes_per_particle") for s, r in mem if s == "wcsph"), None)
        for s, r in mem:
            sm, bg = r["small"], r["big"]
            if not bg.get("particles") or not sm.get("particles"):
                L.append(f"| {s} | run failed (exit {bg.get('_rc')}) | | | | | | |")
                continue
            extra = [f for f in bg.get("fields", []) if f not in base]
            marg = (bg["_rss_bytes"] - sm["_rss_bytes"]) / (bg["particles"] - sm["particles"])
            on = r.get("scene", "scenes/static_droplet.json")
            L.append(f"| {s}{'' if on.endswith('static_droplet.json') else f' ({os.path.basename(on)})'} | {len(bg.get('fields', []))} | {', '.join(extra) or '-'} | {sm['bytes_per_particle']:.0f} / {bg['bytes_per_particle']:.0f} | "
                     f"{'%+.0f' % (bg['bytes_per_particle'] - base_b) if base_b else 'n/a'} | "
                     f"{bg['_rss_bytes'] / bg['particles']:.0f} | {marg:.0f} | {sm['particles']} / {bg['particles']} |")
        L += [""]
        pairs = next((b["pairs"] for b in steps_b if b["scheme"] == "csf" and b["dim"] == 2 and b.get("pairs")), None)
        csf = next((r for s, r in mem if s == "csf" and r["big"].get("particles") and r["small"].get("particles")), None)
        if pairs and csf:
            bg, sm = csf["big"], csf["small"]
            marg = (bg["_rss_bytes"] - sm["_rss_bytes"]) / (bg["particles"] - sm["particles"])
            L += [f"Reading the table: with {pairs:.0f} pairs per particle (inside the support, 2D, h = 1.3 dx, from the benchmark) the "
                  f"selected list is {pairs:.0f} x (4 B j + 8 B r + 16 B w, f per smoothing-length class; rij is recomputed "
                  f"from x, not stored) = {pairs * 28:.0f} B, counted over its room (the Verlet list's length, plus the Verlet "
                  f"list's own 4 B j per candidate), of csf's {bg['bytes_per_particle']:.0f} B per particle; the particle columns are the rest. "
                  "Schemes differ by their columns (tens of bytes) and by extra smoothing-length classes (16 B per pair each: "
                  "shadloo_yildiz_2011's curvature at a scaled h). The measured marginal RSS is "
                  f"{marg - bg['bytes_per_particle']:.0f} B per particle above summary.json's figure: consistent with the "
                  "per-thread build buffers that NeighbourSearch keeps between "
                  "builds (plus x_built, the sorted positions and cell arrays), which Simulation::bytes() does not count.", ""]

    if ov:
        L += ["## Output overhead", "",
              f"`scenes/square_droplet.json` (the default scene, {ov[0]['none']['particles']} particles), `time.max_steps` fixed; "
              f"no output (`--set output.vtk=false --set output.every=1e9`) against output every 100 steps (`output.every` = 100 x "
              f"the mean dt of a probe run = {out_every:.4g} s, ParaView .vtu snapshots + series.csv + metrics + the healthy-state copy). "
              f"Best of {ov[0]['runs'] // 2} alternating runs each; wall_s of summary.json (includes waiting for the background snapshot writer).", "",
              "The runs' own account (summary.json `output_cost`, every run with output): *in loop* is the output timer "
              "(the snapshot copy, metrics, series.csv row and healthy-state copy, on the step loop's thread); *beside writes* "
              "is what the steps that ran while a snapshot was being written in the background, and the 2 steps after each "
              "output, took beyond the median of the 15 quiet steps before them (a Verlet rebuild or a slow moment among "
              "them counts as output, so it errs high); *drain* is the wait for the last file after the loop; *cost* is "
              "their sum over the run's time without them. Not counted: the kernel's later writeback of the files' pages "
              "to disk.", "",
              "| threads | wall s, no output | wall s, every 100 steps | outputs | extra wall time | output timer / loop | "
              "in loop s | steps beside writes | their excess s | drain s | cost (measured in the run) | loads |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for o in ov:
            L.append(f"| {cfg_label(o['threads'], o['policy'])} | {o['none']['wall_s']:.3g} | {o['every']['wall_s']:.3g} | {o['outputs']} | {o['extra']:+.1%} | "
                     f"{o['timer']:.1%} | {output_cost_cols(o['every'].get('output_cost'))} | "
                     f"{o['none']['_load'][0][0]:.2f} / {o['every']['_load'][1][0]:.2f} |")
        for o in big_ov:
            for r in o["runs"]:
                if r.get("output_cost", {}).get("of_run_without") is None:
                    continue
                L.append(f"| {cfg_label(o['threads'], o['policy'])}, {r.get('particles')} particles, {r.get('steps')} steps | | {r['wall_s']:.3g} | "
                         f"{r['_series_rows']} | | {r['timings_s'].get('output', 0) / r['loop_s']:.1%} | {output_cost_cols(r['output_cost'])} | "
                         f"{r['_load'][0][0]:.2f} / {r['_load'][1][0]:.2f} |")
        L += ["", "All runs (wall s): " + "; ".join(
            f"{cfg_label(o['threads'], o['policy'])}: none " + ", ".join(f"{r['wall_s']:.3g}" for r in res["none"] if r.get("wall_s")) +
            " / every100 " + ", ".join(f"{r['wall_s']:.3g}" for r in res["every100"] if r.get("wall_s")) +
            (" (cost measured in each: " + ", ".join(f"{c['of_run_without']:+.2%}" for c in o["costs"]) + ")" if o["costs"] else "")
            for o, (_, res) in zip(ov, outp)), ""]

    L += contention_section(CONTENTION_JSON)

    L += ["## PySPH comparison", ""]
    if py:
        L += [f"From `bash bench/compare_pysph.sh` ({py['date']}, tf = {py['tf']}, one thread, best of {py['repeat']}, "
              f"load {py['load_start']} -> {py['load_end']}, git {py['git_revision']}"
              f"{', build/bin/meniscus built ' + py['meniscus_built'] if py.get('meniscus_built') else ''}). PySPH {py['pysph_version']} "
              f"(Debian python3-pysph), `{py.get('pysph_example')}` with the Morris scheme (summation density, Tait EOS, "
              "smoothed colour, Morris colour gradient and curvature, pressure gradient, Morris viscosity, CSF; one "
              "acceleration evaluation per step), compiled Cython, `--no-openmp`, OMP_NUM_THREADS=1, `--disable-output`; "
              "its wall time is the \"Run took\" line (the solver loop) after a warm-up run that compiled the extensions. "
              f"{py['note']}.", ""]
        if py.get("pysph_error"):
            L += [f"PySPH did not run: `{py['pysph_error']}`", ""]
        L += ["| code | scheme | scene | particles | steps | wall s | particle-steps/s | ratio | load after |", "|---|---|---|---|---|---|---|---|---|"]
        for r in py["rows"]:
            L.append(f"| {r['code']} | {r['scheme']} | {r['scene']} | {r['particles']}"
                     f"{' (+' + str(r['particles_with_ghosts'] - r['particles']) + ' ghosts)' if r.get('particles_with_ghosts') else ''} | "
                     f"{r['steps']} | {r['wall_s']:.3g} | {r['particle_steps_per_s']:.3g} | {fmt(r.get('ratio'))} | {r.get('load_after', '')} |")
        L += ["", "Commands: " + "; ".join(f"`{r['command']}`" for r in py["rows"]), ""]
    else:
        L += ["Not measured: run `bash bench/compare_pysph.sh`, then this script.", ""]

    if prof:
        L += ["## Profile of the target case", "",
              "`perf record` of the target case at 10^4 particles (dx = 0.01), one thread, 300 steps, including the setup; "
              "self time by function.", "", "| self % | function |", "|---|---|"]
        for pct, sym in prof:
            L.append(f"| {pct:.1f} | `{sym[:160]}` |")
        L += [""]

    L += ["## Load average during the measurements", "", "| measurement | load before | load after |", "|---|---|---|"]
    L += [f"| {w} | {load_str(l0)} | {load_str(l1)} |" for w, l0, l1 in loads]
    L += [""]

    os.makedirs(os.path.dirname(DOC), exist_ok=True)
    open(DOC, "w").write("\n".join(L) + "\n")
    print(f"wrote {os.path.relpath(DOC, ROOT)}" + (" and " + ", ".join(os.path.relpath(os.path.join(IMG, c), ROOT) for c in charts) if charts else ""))


if __name__ == "__main__":
    main()
