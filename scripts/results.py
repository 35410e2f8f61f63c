#!/usr/bin/env python3
"""Regenerates docs/results.md: runs the validation scenes and the benchmark harness and writes
their figures with the machine, compiler, thread count and git revision. Nothing in results.md is
typed by hand.

    python3 scripts/results.py [--quick] [--only NAME ...] [--no-matrices | --matrices-from DIR] [--reuse [--keep]]

Needs a built tree (bash scripts/test.sh or cmake --build build). --quick runs reduced versions.
The matrices of matrices/ run with `meniscus matrix` (about 30 minutes on 2 cores); --matrices-from
DIR reads matrix folders DIR/<name> made earlier by the same command instead of running them; with --reuse --keep,
a matrix that DIR does not hold keeps its section of the present file.
--reuse --keep --no-matrices --no-bench adds new runs to results.md without repeating the others: a run with no
summary of its command under runs/results keeps its section of the present file; with --keep, --only NAME ... runs
(or reads from --matrices-from) just those, and every other run and matrix keeps its section.
"""
import argparse
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin", "meniscus")
BENCH = os.path.join(ROOT, "build", "bin", "meniscus_bench")
OUT = os.path.join(ROOT, "runs", "results")

# name, scene, overrides, threads, metrics reported, what the figure is compared with
RUNS = [
    dict(name="taylor_green", section="Basic WCSPH: Taylor-Green vortex (Re = 100, 50x50)",
         scene="scenes/taylor_green.json", sets=[], threads=2,
         metrics=["decay_rate", "decay_rate_exact", "decay_rate_rel_err", "speed_ratio_err"],
         target="decay rate of max|v| within 10% of 8 pi^2 / Re = 0.7896"),
    dict(name="taylor_green_100", section="Basic WCSPH: Taylor-Green vortex (Re = 100, 50x50)",
         scene="scenes/taylor_green.json", sets=["dx=0.01"], threads=2,
         metrics=["decay_rate", "decay_rate_exact", "decay_rate_rel_err", "speed_ratio_err"],
         target="the same at 100x100 (the issue asks for 10% at 50x50)"),
    dict(name="taylor_green_wcsph", section="Basic WCSPH: Taylor-Green vortex (Re = 100, 50x50)",
         scene="scenes/taylor_green.json", sets=["scheme=wcsph", "constants.p_b=0"], threads=2,
         metrics=["decay_rate", "decay_rate_exact", "decay_rate_rel_err", "speed_ratio_err"],
         target="plain WCSPH without the transport-velocity correction, for comparison"),
]
EXTRA = os.path.join(ROOT, "scripts", "results_runs.json")  # further runs added by later issues
MATRICES = ["seed_interface", "laplace_convergence", "stability", "regularisation", "static_long", "oscillation",
            "seed_interface_schemes", "background_pressure"]
PYSPH_ROD = os.path.join(OUT, "pysph_rod")  # scripts/pysph_static_rod.py's results
# PySPH's equilibrium_rod schemes and the Meniscus scheme of the same method.
PYSPH_TWINS = [("morris", "csf"), ("adami", "adami_2010"), ("adami_stress", "momentum_conserving"),
               ("shadloo", "shadloo_yildiz_2011")]
IMG = os.path.join(ROOT, "docs", "img")


def sh(cmd, **kw):
    return subprocess.run(cmd, shell=True, check=True, capture_output=True, text=True, **kw).stdout


def machine():
    cpu = "unknown"
    try:
        for line in sh("lscpu").splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    except Exception:
        pass
    cxx = "unknown"
    try:
        cache = open(os.path.join(ROOT, "build", "CMakeCache.txt")).read()
        comp = [l.split("=", 1)[1] for l in cache.splitlines() if l.startswith("CMAKE_CXX_COMPILER:")][0]
        cxx = sh(f"{comp} --version").splitlines()[0]
        btype = [l.split("=", 1)[1] for l in cache.splitlines() if l.startswith("CMAKE_BUILD_TYPE:")][0]
        native = [l.split("=", 1)[1] for l in cache.splitlines() if l.startswith("MENISCUS_NATIVE:")][0]
        cxx += f", {btype}, -O3" + (" -march=native" if native == "ON" else "")
    except Exception:
        pass
    rev = sh("git -C %s rev-parse --short=12 HEAD" % shlex.quote(ROOT)).strip()
    dirty = sh("git -C %s status --porcelain --untracked-files=no" % shlex.quote(ROOT)).strip()
    return dict(cpu=cpu, cores=os.cpu_count(), cxx=cxx, rev=rev + (" (with uncommitted changes)" if dirty else ""),
                os=platform.platform(), date=datetime.date.today().isoformat())


def scene_command(r, quick):
    """The run's output folder, its argv and the command as results.md shows it."""
    out = os.path.join(OUT, r["name"])
    sets = list(r["sets"]) + (r.get("quick_sets", []) if quick else [])
    cmd = [BIN, "run", r["scene"], "--out", os.path.relpath(out, ROOT), "--force", "--no-progress",
           "--threads", str(r["threads"])] + sum([["--set", s] for s in sets], [])
    return out, cmd, "build/bin/meniscus " + " ".join(shlex.quote(c) for c in cmd[1:])


def reusable(r, quick):
    """runs/results/<name> holds a summary.json made by the same command."""
    out, _, shown = scene_command(r, quick)
    stamp = os.path.join(out, "command.txt")
    return os.path.exists(os.path.join(out, "summary.json")) and os.path.exists(stamp) and open(stamp).read() == shown


def previous_sections(path):
    """The present results.md cut into its run sections ("### name" up to the next heading), its
    matrices part and its benchmark part (each up to the next "## " heading): what --keep copies."""
    runs, parts, cur, buf = {}, {}, None, []
    def flush():
        if cur:
            (runs if cur[0] == "run" else parts)[cur[1]] = buf[:]
    if not os.path.exists(path):
        return runs, parts
    for line in open(path).read().split("\n"):
        if line.startswith("## ") or line.startswith("### "):
            if line.startswith("### Matrix ") and cur and cur[1] == "matrices":
                buf.append(line)
                continue
            flush()
            buf = [line]
            if line.startswith("### "):
                cur = ("run", line[4:].strip())
            elif line.startswith("## Scheme-comparison matrices"):
                cur = ("part", "matrices")
            elif line.startswith("## Neighbour search build"):
                cur = ("part", "bench")
            else:
                cur = None
        elif cur:
            buf.append(line)
    flush()
    # Each matrix's own subsection too ("matrix:NAME"), kept when that matrix is not made anew.
    name = None
    for line in parts.get("matrices", []):
        if line.startswith("### Matrix `"):
            name = "matrix:" + line.split("`")[1]
            parts[name] = []
        if name:
            parts[name].append(line)
    return runs, parts


def run_scene(r, quick, reuse=False):
    out, cmd, shown = scene_command(r, quick)
    stamp = os.path.join(out, "command.txt")
    if reuse and reusable(r, quick):
        return dict(cmd=shown, rc=0, summary=json.load(open(os.path.join(out, "summary.json"))), stderr="")
    # Sleeping (not spinning) OpenMP waits: on a machine shared with other jobs a spinning second
    # thread costs more than it brings.
    env = dict(os.environ, OMP_WAIT_POLICY=os.environ.get("OMP_WAIT_POLICY", "passive"))
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
    if os.path.isdir(out):
        open(stamp, "w").write(shown)
    summary = {}
    try:
        summary = json.load(open(os.path.join(out, "summary.json")))
    except Exception:
        pass
    return dict(cmd=shown, rc=p.returncode, summary=summary, stderr=p.stderr[-500:])


def run_chart(r):
    """The chart of a run entry's optional "chart" object: series.csv columns of this run and of the earlier runs
    named in "with", drawn by apps/plot/series_chart.py into docs/img/results_<name>.png."""
    ch = r.get("chart")
    if not ch:
        return []
    dirs = [os.path.join(OUT, n) for n in ch.get("with", []) + [r["name"]]]
    dirs = [f"{d}={os.path.basename(d)}" for d in dirs if os.path.exists(os.path.join(d, "series.csv"))]
    if not dirs:
        return []
    png = os.path.join(IMG, f"results_{r['name']}.png")
    cmd = ["/usr/bin/python3", os.path.join(ROOT, "apps", "plot", "series_chart.py"), png] + dirs + \
          ["--columns", ",".join(ch["columns"])] + (["--logy"] if ch.get("logy") else []) + \
          (["--ymin", str(ch["ymin"])] if "ymin" in ch else []) + (["--title", ch["title"]] if ch.get("title") else []) + \
          (["--ylabel", ch["ylabel"]] if ch.get("ylabel") else [])
    try:
        p = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        return [f"(chart not made: {e})", ""]
    if p.returncode != 0 or not os.path.exists(png):
        return [f"(chart not made: {p.stderr.strip()[-300:]})", ""]
    return [f"![{r['name']}: {', '.join(ch['columns'])}](img/{os.path.basename(png)})", ""]


def fmt(v):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def csv_rows(path):
    import csv
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        x = float(v)
        return x if x == x else None
    except (TypeError, ValueError):
        return None


def ke_onset(cell_dir, factor=1.01):
    """First time the kinetic energy leaves [KE0/factor, KE0*factor] (None: never)."""
    try:
        rows = csv_rows(os.path.join(cell_dir, "series.csv"))
    except OSError:
        return None
    ke0 = num(rows[0]["ke"]) if rows else None
    for r in rows:
        ke = num(r["ke"])
        if ke0 and (ke is None or ke > ke0 * factor or ke < ke0 / factor):
            return num(r["t"])
    return None


def fit_order(xs, ys):
    import math
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x and y and x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    den = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / den if den > 0 else None


def matrix_section(name, mdir, cmd):
    """Tables and charts of one matrix folder, with the analysis its issue asks for."""
    import shutil
    mj = json.load(open(os.path.join(mdir, "matrix.json")))
    cells = mj["cells"]
    revs = sorted({json.load(open(os.path.join(mdir, c["dir"], "summary.json"))).get("git_revision", "?")
                   for c in cells if os.path.exists(os.path.join(mdir, c["dir"], "summary.json"))})
    lines = [f"### Matrix `{name}`", "", mj["definition"].get("description", ""), "",
             f"Command: `{cmd}` (cells run at git revision {', '.join(revs) or '?'})", ""]
    labels = mj.get("labels", {})
    axes = mj["axes"]
    metrics = sorted({k for c in cells for k in c.get("metrics", {})})
    show = [k for k in metrics if k.endswith("rel_err") or k in ("ke_rel_change_max", "mixing_fraction", "circularity",
                                                                   "spurious_ca", "dp", "dp_rel_err_sd", "largest_void",
                                                                   "spurious_ca_max_late", "period")]
    lines += ["| cell | " + " | ".join(labels.get(a, a) for a in axes) + " | status | t_fail | particles | steps | us/particle-step | "
              + " | ".join(show) + " |", "|---" * (6 + len(axes) + len(show)) + "|"]
    for c in cells:
        lines.append(f"| {c['id']} | " + " | ".join(str(c['axes'].get(a)) for a in axes) +
                     f" | {c['status']} | {fmt(c.get('t_fail'))} | {fmt(c.get('particles'))} | {fmt(c.get('steps'))} | "
                     f"{fmt(c.get('us_per_particle_step'))} | " + " | ".join(fmt(c.get('metrics', {}).get(k)) for k in show) + " |")
    lines.append("")
    if name == "seed_interface":
        lines += seed_ranking(mdir, cells)
    if name == "seed_interface_schemes":
        lines += seed_schemes_ranking(mdir, cells)
    if name == "laplace_convergence":
        by = {}
        for c in cells:
            if c["status"] == "completed":
                by.setdefault(c["axes"]["scheme"], []).append((c["axes"]["dx"], c["metrics"].get("dp_rel_err")))
        lines += ["Fitted order of dp_rel_err in dx (least squares over the completed cells; R/dx = 0.25/dx):", "",
                  "| scheme | " + " | ".join(f"R/dx = {0.25 / d:.0f}" for d in sorted({c['axes']['dx'] for c in cells}, reverse=True))
                  + " | order |", "|---" * (2 + len({c['axes']['dx'] for c in cells})) + "|"]
        for sch, pts in by.items():
            pts.sort(reverse=True)
            o = fit_order([p[0] for p in pts], [p[1] for p in pts])
            lines.append(f"| {sch} | " + " | ".join(fmt(p[1]) for p in pts) + f" | {fmt(o)} |")
        lines.append("")
    if name == "regularisation":
        lines += regularisation_table(cells)
    if name in ("static_long", "background_pressure"):
        lines += verdicts(cells, [("stable to t_end", lambda c, m: c["status"] == "completed"),
                                  ("\\|dp_rel_err\\| <= 1%", lambda c, m: abs(m.get("dp_rel_err", 1)) <= 0.01),
                                  ("spurious_ca_max_late <= 1e-3", lambda c, m: m.get("spurious_ca_max_late", 1) <= 1e-3)])
    if name == "oscillation":
        lines += verdicts(cells, [("period within 3% of period_viscous",
                                   lambda c, m: c["status"] == "completed" and abs(m.get("period_viscous_rel_err") or 1) <= 0.03)])
    if name == "stability":
        smooth = [c for c in cells if c["axes"].get("kernel") in ("quintic_spline", "wendland_c4")]
        lines += ["Every resolution (dx = 0.04, 0.02, 0.01) with the quintic spline and Wendland C4:", ""]
        lines += verdicts(smooth, [("completed to t = 1", lambda c, m: c["status"] == "completed")])
        judged = [c for c in smooth if c["axes"].get("dx") == 0.01]
        lines += ["Circularity and voids at dx = 0.01, by scheme (cells passing both of the 8 each):", "",
                  "| scheme | pass | worst circularity | worst largest_void |", "|---|---|---|---|"]
        for sch in dict.fromkeys(c["axes"]["scheme"] for c in judged):
            mine = [c["metrics"] for c in judged if c["axes"]["scheme"] == sch and c["status"] == "completed"]
            good = sum((m.get("circularity") or 1) <= 0.005 and (m.get("largest_void") or 9) <= 0.9 for m in mine)
            lines.append(f"| {sch} | {good} of {len(mine)} | {100 * max(m.get('circularity') or 0 for m in mine):.2f}% | "
                         f"{max(m.get('largest_void') or 0 for m in mine):.3f} dx |")
        lines.append("")
        lines += ["Judged at dx = 0.01 with the quintic spline and Wendland C4 (completed to t = 1, circularity <= 0.5%, "
                  "largest_void <= 0.9 dx):", ""]
        lines += verdicts(judged, [("completed", lambda c, m: c["status"] == "completed"),
                                   ("circularity <= 0.5%", lambda c, m: c["status"] == "completed" and (m.get("circularity") or 1) <= 0.005),
                                   ("largest_void <= 0.9", lambda c, m: c["status"] == "completed" and (m.get("largest_void") or 9) <= 0.9)])
        cubic = [c for c in cells if c["axes"].get("kernel") == "cubic_spline" and c["status"] not in ("completed", "pending", "interrupted")]
        unrun = [c for c in cells if c["status"] in ("pending", "interrupted")]
        if unrun:
            lines += [f"{len(unrun)} of {len(cells)} cells were not run to the end ({unrun[0]['id']} to {unrun[-1]['id']}, pending or interrupted).", ""]
        if cubic:
            lines += ["The cubic spline's failures and their reasons:", ""]
            for c in cubic:
                lines.append(f"- {c['id']} " + ", ".join(f"{labels.get(a, a)} {c['axes'].get(a)}" for a in axes if a != "kernel")
                             + f": {c['status']} at t = {fmt(c.get('t_fail'))}: {c.get('reason', '')}")
            lines.append("")
    os.makedirs(IMG, exist_ok=True)
    extra = sorted(f[:-4] for f in os.listdir(os.path.join(mdir, "charts")) if f.startswith("series_overlay_by_") and f.endswith(".png")) \
        if os.path.isdir(os.path.join(mdir, "charts")) else []
    for chart in ["series_overlay"] + extra + ["accuracy_vs_cost", "stability_map", "convergence"]:
        src = os.path.join(mdir, "charts", chart + ".png")
        if os.path.exists(src):
            dst = os.path.join(IMG, f"matrix_{name}_{chart}.png")
            shutil.copyfile(src, dst)
            lines += [f"![{name}: {chart}](img/{os.path.basename(dst)})", ""]
    return lines


def pysph_rod_section(bp_dir):
    """PySPH's equilibrium_rod.py measured like static_droplet, beside the Meniscus scheme of the same method with
    and without the EOS's background pressure (the background_pressure matrix in bp_dir)."""
    lines = ["## PySPH's equilibrium rod, measured like static_droplet", "",
             "PySPH's example pysph/examples/surface_tension/equilibrium_rod.py (Debian python3-pysph) run unchanged to t = 10 "
             "but for an output every 15 steps, and measured over t in [5, 10] with Meniscus' laplace_pressure metric (dp "
             "against sigma/R_eq, R_eq from the inner area, particles within 2h of the interface left out) and with PySPH's "
             "own post-processing (particles with N < 1, against sigma/R = 4). PySPH runs at R/dx = 12.5, quintic, "
             "h = 1.5 dx, fixed dt = 3.375e-4, from rest at p = 0, and its EOS carries the background pressure "
             "p0 = rho0 c0^2 = 400. Beside it, the Meniscus scheme of the same method (matrix background_pressure: the "
             "static droplet at R/dx = 12.5 to t = 10, started at its Laplace pressure) with the shipped EOS "
             "(eos_p_b = 0) and with PySPH's background pressure (eos_p_b = 400). Signed errors.", ""]
    cells = {}
    if os.path.exists(os.path.join(bp_dir, "matrix.json")):
        for c in json.load(open(os.path.join(bp_dir, "matrix.json")))["cells"]:
            cells[(c["axes"].get("scheme"), c["axes"].get("constants.eos_p_b"))] = c
    def signed_err(scheme, pb):
        """The completed cell's signed dp error, or None."""
        c = cells.get((scheme, pb))
        return c["metrics"]["dp"] / c["metrics"]["dp_exact"] - 1 if c and c["status"] == "completed" else None

    def ours(scheme, pb):
        c = cells.get((scheme, pb))
        if signed_err(scheme, pb) is None:
            return "not run" if not c else c["status"], ""
        return f"{100 * signed_err(scheme, pb):+.2f}%", fmt(c["metrics"].get("spurious_ca_max_late"))
    lines += ["| PySPH scheme | PySPH dp vs sigma/R_eq | PySPH's own post-processing vs 4 | PySPH spurious Ca max | Meniscus scheme "
              "| eos_p_b = 0 | spurious Ca | eos_p_b = 400 | spurious Ca |", "|---" * 9 + "|"]
    cmds = []
    for ps, ms in PYSPH_TWINS:
        f = os.path.join(PYSPH_ROD, ps + ".json")
        if os.path.exists(f):
            r = json.load(open(f))
            theirs = [f"{100 * r['dp_signed_err']:+.2f}%", f"{100 * r['dp_pysph_rel_err']:+.2f}%", fmt(r["spurious_ca_max_late"])]
            cmds.append(f"- {ps} (PySPH {r['pysph_version']}, {r['date']}, {r['host']}): `{r['command']}`")
        else:
            theirs = ["not run", "", ""]
        lines.append(f"| {ps} | " + " | ".join(theirs) + f" | {ms} | " + " | ".join(ours(ms, 0)) + " | " + " | ".join(ours(ms, 400)) + " |")
    shifts = [f"{ms} {100 * (signed_err(ms, 400) - signed_err(ms, 0)):+.2f}" for _, ms in PYSPH_TWINS
              if signed_err(ms, 0) is not None and signed_err(ms, 400) is not None]
    if shifts:
        lines += ["", "The background pressure moves the signed dp error by (percentage points): " + ", ".join(shifts) +
                  ": a shift of either sign, not a correction that every scheme shares."]
    lines += ["", "PySPH commands (then `/usr/bin/python3 scripts/pysph_static_rod.py --reuse --scheme ...` measures them):", ""]
    lines += cmds or ["- none run"]
    lines.append("")
    return lines


def verdicts(cells, checks):
    """How many cells pass each check, and which fail it."""
    lines = ["| check | pass | failing cells |", "|---|---|---|"]
    for label, ok in checks:
        bad = [c for c in cells if not ok(c, c.get("metrics", {}))]
        names = ", ".join(f"{c['id']} (" + ", ".join(str(v) for v in c["axes"].values()) + ")" for c in bad)
        lines.append(f"| {label} | {len(cells) - len(bad)} of {len(cells)} | {names or 'none'} |")
    lines.append("")
    return lines


def regularisation_table(cells):
    """dp_rel_err (+- dp_rel_err_sd) of every scheme x regularisation at each R/dx, the cost, and what each
    remedy buys and costs against none over the schemes."""
    dxs = sorted({c["axes"]["dx"] for c in cells}, reverse=True)
    regs = []
    for c in cells:
        if c["axes"]["regularisation"] not in regs:
            regs.append(c["axes"]["regularisation"])
    at = {(c["axes"]["scheme"], c["axes"]["regularisation"], c["axes"]["dx"]): c for c in cells}
    schemes = []
    for c in cells:
        if c["axes"]["scheme"] not in schemes:
            schemes.append(c["axes"]["scheme"])

    def err(c):
        if not c or c["status"] != "completed":
            return c["status"] if c else "-"
        m = c.get("metrics", {})
        return f"{fmt(m.get('dp_rel_err'))} +- {fmt(m.get('dp_rel_err_sd'))}"

    lines = ["dp_rel_err +- dp_rel_err_sd by scheme and regularisation (R/dx = 0.25/dx), and the cost at the finest "
             "resolution:", "",
             "| scheme | regularisation | " + " | ".join(f"R/dx = {0.25 / d:.0f}" for d in dxs) + " | us/particle-step |",
             "|---" * (3 + len(dxs)) + "|"]
    for sch in schemes:
        for r in regs:
            fine = at.get((sch, r, dxs[-1]))
            lines.append(f"| {sch} | {r} | " + " | ".join(err(at.get((sch, r, d))) for d in dxs) +
                         f" | {fmt(fine.get('us_per_particle_step')) if fine else '-'} |")
    lines.append("")
    # What each remedy buys and costs, against none, over the schemes where both completed at the finest dx.
    for r in regs[1:]:
        gains, costs, failed = [], [], 0
        for sch in schemes:
            a, b = at.get((sch, regs[0], dxs[-1])), at.get((sch, r, dxs[-1]))
            if not (a and b) or a["status"] != "completed" or b["status"] != "completed":
                failed += 1
                continue
            ea, eb = a["metrics"].get("dp_rel_err"), b["metrics"].get("dp_rel_err")
            if ea and eb:
                gains.append(ea / eb)
            if a.get("us_per_particle_step") and b.get("us_per_particle_step"):
                costs.append(b["us_per_particle_step"] / a["us_per_particle_step"])
        if gains:
            gains.sort()
            costs.sort()
            lines.append(f"- **{r}** against {regs[0]} at R/dx = {0.25 / dxs[-1]:.0f}: the dp error divided by "
                         f"{fmt(gains[len(gains) // 2])} (median over {len(gains)} schemes; from {fmt(gains[0])} to {fmt(gains[-1])}), "
                         f"at {fmt(costs[len(costs) // 2]) if costs else '?'} times the cost per particle-step"
                         + (f"; {failed} scheme(s) without both cells completed" if failed else "") + ".")
    lines.append("")
    return lines


def stability_key(mdir, c):
    """Order of stability of an interface-stability cell: completed, then the later departure of KE from
    KE0 +- 1%, then the smaller max |KE/KE0 - 1|."""
    on = ke_onset(os.path.join(mdir, c["dir"]))
    return (c["status"] == "completed", on if on is not None else 1e9, -(c["metrics"].get("ke_rel_change_max") or 0))


def seed_ranking(mdir, cells):
    """The reference's claims on the interface-stability study, checked on our cells: a cell is more
    stable when it stays completed, its kinetic energy leaves KE0 +- 1% later, and it grows less."""
    key = lambda c: stability_key(mdir, c)
    lines = ["Stability ranking (status, then the time the kinetic energy leaves KE0 +- 1%, then max |KE/KE0 - 1|):", "",
             "| kernel | h | status | KE leaves +-1% at t = | max \\|KE/KE0 - 1\\| | mixing_fraction |", "|---|---|---|---|---|---|"]
    for c in sorted(cells, key=key, reverse=True):
        on = ke_onset(os.path.join(mdir, c["dir"]))
        lines.append(f"| {c['axes'].get('kernel')} | {c['axes'].get('smoothing')} | {c['status']} | "
                     f"{fmt(on) if on is not None else 'never'} | {fmt(c['metrics'].get('ke_rel_change_max'))} | "
                     f"{fmt(c['metrics'].get('mixing_fraction'))} |")
    lines.append("")
    get = {(c["axes"].get("kernel"), c["axes"].get("smoothing")): key(c) for c in cells}
    claims = []
    for k in ("cubic_spline", "quintic_spline"):
        order = [("varied", "1.5 dx"), ("1.5 dx", "1.0 dx")]
        for a, b in order:
            if (k, a) in get and (k, b) in get:
                claims.append((f"{k}: {a} more stable than {b}", get[(k, a)] > get[(k, b)]))
    for h in ("1.0 dx", "1.5 dx", "varied"):
        if ("quintic_spline", h) in get and ("cubic_spline", h) in get:
            claims.append((f"h = {h}: quintic more stable than cubic", get[("quintic_spline", h)] > get[("cubic_spline", h)]))
    lines += ["The reference's ranking against ours:", ""]
    lines += [f"- {txt}: {'matches' if ok else 'does not match'}" for txt, ok in claims]
    n_ok = sum(ok for _, ok in claims)
    lines += ["", f"{n_ok} of {len(claims)} of the reference's pairwise claims hold on our runs.", ""]
    return lines


def seed_schemes_ranking(mdir, cells):
    """The reference's two claims (1.5 dx above 1.0 dx, quintic above cubic) for every scheme and
    regularisation of seed_interface_schemes, with seed_ranking's order of stability."""
    key = lambda c: stability_key(mdir, c)
    groups = {}
    for c in cells:
        groups.setdefault((c["axes"].get("scheme"), c["axes"].get("regularisation")), {})[
            (c["axes"].get("kernel"), c["axes"].get("smoothing"))] = key(c)
    lines = ["The reference's ranking for each scheme (1.5 dx more stable than 1.0 dx for each kernel; quintic more "
             "stable than cubic for each h; stability ordered as in seed_interface: completed, then the later departure "
             "of KE from KE0 +- 1%, then the smaller max |KE/KE0 - 1|; a tie counts as no):", "",
             "| scheme | regularisation | 1.5 dx > 1.0 dx (cubic, quintic) | quintic > cubic (1.0 dx, 1.5 dx) | claims that hold |",
             "|---|---|---|---|---|"]
    total = held = 0
    for (sch, reg), g in groups.items():
        hs = [g[(k, "1.5 dx")] > g[(k, "1.0 dx")] for k in ("cubic_spline", "quintic_spline") if (k, "1.5 dx") in g and (k, "1.0 dx") in g]
        ks = [g[("quintic_spline", h)] > g[("cubic_spline", h)] for h in ("1.0 dx", "1.5 dx") if ("quintic_spline", h) in g and ("cubic_spline", h) in g]
        yn = lambda v: ", ".join("yes" if x else "no" for x in v)
        lines.append(f"| {sch} | {reg} | {yn(hs)} | {yn(ks)} | {sum(hs) + sum(ks)} of {len(hs) + len(ks)} |")
        total += len(hs) + len(ks)
        held += sum(hs) + sum(ks)
    lines += ["", f"{held} of {total} of the reference's pairwise claims hold over the schemes and regularisations.", ""]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="reduced runs")
    ap.add_argument("--only", nargs="*", help="run only these names")
    ap.add_argument("--no-bench", action="store_true")
    ap.add_argument("--no-matrices", action="store_true", help="skip the matrices of matrices/")
    ap.add_argument("--reuse", action="store_true",
                    help="take runs/results/<name> as it is when it holds a summary.json of the same command (its git "
                         "revision is shown)")
    ap.add_argument("--matrices-from", help="read matrix folders DIR/<name> made earlier instead of running them")
    ap.add_argument("--keep", action="store_true",
                    help="with --reuse: a run whose folder runs/results/<name> holds no summary of the same command keeps "
                         "its section of the present docs/results.md (its own command and git revision) instead of running "
                         "again; so do the matrices with --no-matrices and the benchmark table with --no-bench")
    a = ap.parse_args()
    if a.keep and not a.reuse:
        sys.exit("--keep needs --reuse")
    kept_runs, kept_parts = previous_sections(os.path.join(ROOT, "docs", "results.md")) if a.keep else ({}, {})
    kept, fresh = [], []
    if not os.path.exists(BIN):
        sys.exit("build/bin/meniscus not found: build first (bash scripts/test.sh)")
    runs = list(RUNS)
    if os.path.exists(EXTRA):
        runs += json.load(open(EXTRA))
    if a.only and not a.keep:
        runs = [r for r in runs if r["name"] in a.only]
    m = machine()
    lines = ["# Measured results", "",
             "Generated by `python3 scripts/results.py` — do not edit by hand. Momentum drift is the largest "
             "|P(t) - P(0)| over the outputs divided by the largest sum of m|v| (summary.json `momentum_drift_rel`).", "",
             f"- date: {m['date']}", f"- machine: {m['cpu']}, {m['cores']} cores; {m['os']}",
             f"- compiler: {m['cxx']}", f"- git revision: {m['rev']}", ""]
    section = None
    for r in runs:
        if not os.path.exists(os.path.join(ROOT, r["scene"])):
            continue
        if r["section"] != section:
            section = r["section"]
            lines += [f"## {section}", ""]
        wanted = not a.only or r["name"] in a.only
        if a.keep and r["name"] in kept_runs and (not wanted or (not a.only and not reusable(r, a.quick))):
            block = kept_runs[r["name"]]
            while block and not block[-1]:
                block = block[:-1]
            lines += block + [""]
            kept.append(r["name"])
            continue
        if not wanted:
            continue
        fresh.append(r["name"])
        res = run_scene(r, a.quick, a.reuse)
        s = res["summary"]
        lines += [f"### {r['name']}", "", f"Target: {r['target']}.", "",
                  f"Command: `{res['cmd']}`" + (f" (git revision {s.get('git_revision')})" if s.get("git_revision") else ""), ""]
        if not s:
            lines += [f"Run failed (exit {res['rc']}): `{res['stderr'].strip()}`", ""]
            continue
        met = s.get("metrics", {})
        keys = [k for k in r["metrics"] if k in met]
        lines += ["| status | particles | steps | wall s | us/particle-step | threads | momentum drift | " + " | ".join(keys) + " |",
                  "|---" * (7 + len(keys)) + "|",
                  f"| {s['status']} | {s['particles']} | {s['steps']} | {fmt(s['wall_s'])} | {fmt(s['us_per_particle_step'])} | "
                  f"{s['threads']} | {fmt(s.get('momentum_drift_rel'))} | " + " | ".join(fmt(met[k]) for k in keys) + " |", ""]
        if s.get("unstable_reason"):
            lines += [f"Unstable: {s['unstable_reason']}", ""]
        lines += run_chart(r)
    if not a.no_matrices and not (a.only and not set(a.only) & set(MATRICES) and not a.keep):
        lines += ["## Scheme-comparison matrices", "",
                  "Each matrix is one `meniscus matrix` run: every cell a `meniscus run` of the scene with the cell's overrides "
                  "(matrices/*.json); the charts are made by apps/plot/charts.py.", ""]
        for name in MATRICES:
            if a.only and name not in a.only and not a.keep:
                continue
            if a.only and name not in a.only:
                mdir = os.path.join(os.devnull, name)  # not made anew: keeps its section below
            elif a.matrices_from:
                mdir = os.path.join(a.matrices_from, name)
            else:
                mdir = os.path.join(OUT, "matrix_" + name)
                subprocess.run([BIN, "matrix", f"matrices/{name}.json", "--out", os.path.relpath(mdir, ROOT), "--force",
                                "--no-progress"], cwd=ROOT, capture_output=True, text=True)
            cmd = f"build/bin/meniscus matrix matrices/{name}.json --out {os.path.relpath(mdir, ROOT) if not a.matrices_from else mdir}"
            if os.path.exists(os.path.join(mdir, "command.txt")):  # a folder made another way says how
                cmd = open(os.path.join(mdir, "command.txt")).read().strip()
            if os.path.exists(os.path.join(mdir, "matrix.json")):
                lines += matrix_section(name, mdir, cmd)
                fresh.append("matrix " + name)
            elif a.keep and "matrix:" + name in kept_parts:
                block = kept_parts["matrix:" + name]
                while block and not block[-1]:
                    block = block[:-1]
                lines += block + [""]
                kept.append("matrix " + name)
            else:
                lines += [f"### Matrix `{name}`", "", f"not run: no {mdir}/matrix.json", ""]
    elif a.keep and "matrices" in kept_parts:
        lines += kept_parts["matrices"]
        kept.append("matrices")
    if os.path.isdir(PYSPH_ROD):
        bp = os.path.join(a.matrices_from, "background_pressure") if a.matrices_from else os.path.join(OUT, "matrix_background_pressure")
        lines += pysph_rod_section(bp)
    if a.keep and a.no_bench and "bench" in kept_parts:
        lines += kept_parts["bench"]
        kept.append("bench")
    elif not a.no_bench and os.path.exists(BENCH):
        lines += ["## Neighbour search build (Google Benchmark, one thread)", "",
                  "Command: `OMP_NUM_THREADS=1 build/bin/meniscus_bench --benchmark_filter=NeighbourBuild`", "",
                  "| dim | particles | distribution | neighbours/particle | ns per particle |", "|---|---|---|---|---|"]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        js = json.loads(subprocess.run([BENCH, "--benchmark_filter=NeighbourBuild", "--benchmark_format=json"]
                                       + (["--benchmark_min_time=0.05"] if a.quick else []),
                                       capture_output=True, text=True, env=env, check=True).stdout)
        for b in js["benchmarks"]:
            parts = b["name"].split("/")
            dim = parts[0][-2]
            lines.append(f"| {dim} | {int(b['particles'])} | {'droplet' if parts[2] == '1' else 'uniform'} | "
                         f"{b['neighbours']:.1f} | {b['ns_per_particle']:.0f} |")
        lines.append("")
    if kept:
        note = (f"- made by this generation: {', '.join(fresh) if fresh else 'none'}; the other {len(kept)} sections are kept from the "
                f"previous docs/results.md (`--keep`), each with the command and git revision it was made with")
        lines.insert(lines.index(f"- git revision: {m['rev']}") + 1, note)
    while lines and not lines[-1]:
        lines.pop()
    os.makedirs(os.path.join(ROOT, "docs"), exist_ok=True)
    open(os.path.join(ROOT, "docs", "results.md"), "w").write("\n".join(lines) + "\n")
    print("wrote docs/results.md")


if __name__ == "__main__":
    main()
