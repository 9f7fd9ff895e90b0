"""Speed of aggregate generation and fragment analysis, and a comparison with pyfracval (FracVAL).

- one aggregate of N = 4,096 at Df = 2.05, kf = 1.3 (tuned pca and cca, ballistic bcca): wall time (median) and
  the fractal-law ratio kf (Rg/a)^Df / N (1 = exact);
- fragment analysis (cKDTree links + connected components) of 1,000,000 spheres;
- pyfracval, if importable: same N, Df, kf, monodisperse. It is not a dependency of multiscale; install it in the
  benchmark's own environment only:  python3 -m venv /tmp/benchenv && /tmp/benchenv/bin/pip install pyfracval
  and pass  --pyfracval /tmp/benchenv/bin/python  (it runs in that interpreter, in a subprocess).

    python workflows/benchmarks/aggregates_and_fragments.py [--repeats 3] [--pyfracval PYTHON] [--pyfracval-n 1024]
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import time

import numpy as np

from multiscale.mesoscale.aggregate import generate
from multiscale.mesoscale.fragments import find_fragments
from multiscale.mesoscale.morphology import fractal_law_ratio, radius_of_gyration

PYFRACVAL = r"""
import json, logging, sys, tempfile, time
import numpy as np
logging.disable(logging.CRITICAL)
from pyfracval.main_runner import run_simulation
n, df, kf = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
cfg = dict(N=n, Df=df, kf=kf, rp_g=0.5, rp_gstd=1.0, tol_ov=1e-6, n_subcl_percentage=0.1, ext_case=0)
t = time.perf_counter()
ok, x, r = run_simulation(1, cfg, output_base_dir=tempfile.mkdtemp(), seed=1)
dt = time.perf_counter() - t
rg = float(np.sqrt(np.mean(np.sum((x - x.mean(0)) ** 2, 1)))) if ok else float("nan")
print(json.dumps({"ok": bool(ok), "seconds": dt, "rg": rg}))
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pyfracval", help="python interpreter that has pyfracval installed")
    ap.add_argument("--pyfracval-n", type=int, default=1024, help="N for the pyfracval comparison (slow beyond)")
    args = ap.parse_args()
    n, df, kf = 4096, 2.05, 1.3
    print(f"machine: {platform.node()} {platform.machine()}")
    for method in ("pca", "cca", "bcca"):
        times, ratios = [], []
        for s in range(args.repeats):
            t = time.perf_counter()
            atoms = generate(n, df, kf, method, seed=s)
            times.append(time.perf_counter() - t)
            ratios.append(fractal_law_ratio(n, radius_of_gyration(atoms.positions), df, kf, 0.5))
        print(f"generate N={n} Df={df} kf={kf} {method:4s}: {statistics.median(times):.3f} s (median of "
              f"{args.repeats}); fractal-law ratio {min(ratios):.6f}-{max(ratios):.6f}"
              + ("  (untuned: Df ~1.86 whatever is asked)" if method == "bcca" else ""))
    rng = np.random.default_rng(0)
    x = rng.random((1_000_000, 3)) * 100.0
    t = time.perf_counter()
    frag = find_fragments(x, 0.35)
    print(f"fragments of 1,000,000 spheres: {time.perf_counter() - t:.3f} s ({frag.n_fragments} fragments, "
          f"largest {frag.largest}, {frag.n_links} links)")
    if args.pyfracval:
        m = args.pyfracval_n
        t = time.perf_counter()
        atoms = generate(m, df, kf, "cca", seed=1)
        ours = time.perf_counter() - t
        ratio = fractal_law_ratio(m, radius_of_gyration(atoms.positions), df, kf, 0.5)
        out = subprocess.run([args.pyfracval, "-c", PYFRACVAL, str(m), str(df), str(kf)], capture_output=True,
                             text=True, check=True)
        res = json.loads(out.stdout.strip().splitlines()[-1])
        their = fractal_law_ratio(m, res["rg"], df, kf, 0.5) if res["ok"] else float("nan")
        print(f"N={m}: multiscale cca {ours:.3f} s (ratio {ratio:.6f}); pyfracval {res['seconds']:.3f} s "
              f"(ratio {their:.6f}, success {res['ok']}); speed-up {res['seconds'] / ours:.1f}x")


if __name__ == "__main__":
    main()
