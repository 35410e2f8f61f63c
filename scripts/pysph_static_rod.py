#!/usr/bin/python3
"""The static droplet in PySPH (Debian python3-pysph): its equilibrium_rod.py example, measured the way Meniscus
measures static_droplet, so that a scheme's figure can be told apart from our set-up of it (issue 35).

Usage: /usr/bin/python3 scripts/pysph_static_rod.py [--scheme S ...] [--tf 10] [--out runs/results/pysph_rod]
                                                   [--jobs 2] [--reuse]

Each scheme (morris, adami, adami_stress, shadloo, tvf: PySPH's names) runs equilibrium_rod.py unchanged but for
--tf and an output every 15 steps (5e-3 s, ten samples per acoustic period L/c0 = 0.05), one thread, into OUT/S;
--reuse analyses an existing OUT/S instead. Over t in [tf/2, tf] it reports, into OUT/S.json:
  - dp_pysph: PySPH's own post-processing (mean p of the particles with N < 1 inside r < 0.25 minus outside),
    against sigma/R = 4;
  - dp, dp_exact, dp_rel_err: Meniscus' laplace_pressure metric (R_eq = sqrt(sum m/rho / pi) of the colour-1
    particles, inner mean p for r < R_eq - 2h, outer for r > R_eq + 2h, about the colour-1 centre of mass),
    against sigma/R_eq;
  - spurious_ca_max_late: mu max|v| / sigma (mu = rho nu = 0.05) at its largest over the samples.
PySPH's setup: R/dx = 12.5, quintic, h = 1.5 dx, sigma = 1, nu = 0.05, c0 = 20, fixed dt = 3.375e-4, p0 = rho0 c0^2
(the background pressure of its EOS), started at rest with p = 0. A run to t = 10 takes about 17 minutes a scheme.
"""
import argparse
import datetime
import glob
import json
import os
import platform
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCHEMES = ["morris", "adami", "adami_stress", "shadloo", "tvf"]


def example():
    try:
        import pysph
    except ImportError:
        sys.exit("PySPH not found for this interpreter: apt-get install python3-pysph (and run with /usr/bin/python3)")
    return os.path.join(os.path.dirname(pysph.__file__), "examples", "surface_tension", "equilibrium_rod.py"), pysph.__version__


def command(scheme, tf, d):
    return [sys.executable, example()[0], "--scheme", scheme, "--tf", str(tf), "--pfreq", "15", "-d", d, "-q"]


def analyse(d, tf):
    import numpy as np
    from pysph.solver.utils import load
    files = sorted(glob.glob(os.path.join(d, "equilibrium_rod_*.hdf5")), key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))
    h, mu, sigma = 1.5 * 0.02, 0.05, 1.0
    rows = []
    for f in files:
        data = load(f)
        t = data["solver_data"]["t"]
        if t < 0.5 * tf - 1e-9:
            continue
        pa = data["arrays"]["fluid"]
        r2 = pa.x ** 2 + pa.y ** 2
        sel = pa.N < 1
        dp_pysph = pa.p[sel & (r2 < 0.0625)].mean() - pa.p[sel & (r2 >= 0.0625)].mean()
        inner = pa.color > 0.5
        R = np.sqrt((pa.m[inner] / pa.rho[inner]).sum() / np.pi)
        cx, cy = pa.x[inner].mean(), pa.y[inner].mean()
        rr = np.sqrt((pa.x - cx) ** 2 + (pa.y - cy) ** 2)
        dp = pa.p[inner & (rr < R - 2 * h)].mean() - pa.p[~inner & (rr > R + 2 * h)].mean()
        rows.append((t, dp_pysph, dp, sigma / R, mu * np.hypot(pa.u, pa.v).max() / sigma))
    if not rows:
        return None
    a = np.array(rows)
    dp, exact = a[:, 2].mean(), a[:, 3].mean()
    return dict(samples=len(a), t_from=float(a[0, 0]), t_to=float(a[-1, 0]), dp_pysph=float(a[:, 1].mean()),
                dp_pysph_rel_err=float(a[:, 1].mean() / 4.0 - 1), dp=float(dp), dp_exact=float(exact),
                dp_rel_err=float(abs(dp - exact) / exact), dp_signed_err=float(dp / exact - 1),
                spurious_ca_max_late=float(a[:, 4].max()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", nargs="*", default=["morris", "adami"], choices=SCHEMES)
    ap.add_argument("--tf", type=float, default=10.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "results", "pysph_rod"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="analyse OUT/S as it is (no run)")
    a = ap.parse_args()
    script, version = example()
    os.makedirs(a.out, exist_ok=True)
    todo = [] if a.reuse else a.scheme
    env = dict(os.environ, OMP_NUM_THREADS="1")
    running = []
    for s in todo:
        while len(running) >= a.jobs:
            running.pop(0).wait()
        d = os.path.join(a.out, s)
        print("running", " ".join(command(s, a.tf, d)), flush=True)
        running.append(subprocess.Popen(command(s, a.tf, d), env=env, stdout=subprocess.DEVNULL, stderr=open(d + ".log", "w")))
    for p in running:
        p.wait()
    for s in a.scheme:
        d = os.path.join(a.out, s)
        res = analyse(d, a.tf)
        if res is None:
            print(f"{s}: no output at t >= {a.tf / 2} in {d}")
            continue
        res.update(scheme=s, tf=a.tf, pysph_version=version, date=datetime.datetime.now().isoformat(timespec="seconds"),
                   host=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
                   command="OMP_NUM_THREADS=1 /usr/bin/python3 " + " ".join([script] + command(s, a.tf, os.path.relpath(d, ROOT))[2:]))
        json.dump(res, open(d + ".json", "w"), indent=2)
        print(f"{s}: dp {res['dp']:.4f} vs sigma/R_eq {res['dp_exact']:.4f} ({100 * res['dp_signed_err']:+.2f}%); "
              f"PySPH's own post-processing {res['dp_pysph']:.4f} vs 4 ({100 * res['dp_pysph_rel_err']:+.2f}%); "
              f"spurious Ca max {res['spurious_ca_max_late']:.2e} -> {d}.json")


if __name__ == "__main__":
    main()
