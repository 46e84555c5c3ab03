"""How SEDS's defaults (``init``, ``mixture_weight``, ``max_iter``) were chosen: a validation split of
the 30 LASA motions disjoint from ``bench/seds_lasa.py``'s test demos (train on demos 0-2, validate
on demo 3; the bench tests on demos 4-6), every setting of a small grid against the convex LPV-DS
baseline (cvxpy) and ``LPVDS`` in the same run. Prints per setting the mean validation velocity RMSE
and the median fit time (wall clock, 1 BLAS thread).

    .venv/bin/python bench/seds_lasa_select.py [--components 6] [--weights 0,0.1,0.3]
        [--iters 10,15,25] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from seds_lasa import STEP, CvxpyLPVDS, have_cvxpy, load_lasa  # noqa: E402

from workbench.learn.lpvds import LPVDS  # noqa: E402
from workbench.learn.seds import SEDS  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--components", type=int, default=6)
    ap.add_argument("--weights", default="0,0.1,0.3", help="mixture_weight values")
    ap.add_argument("--iters", default="10,15,25", help="max_iter values")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    K = args.components
    makers = {f"SEDS w={w:g} it={i}": (lambda w=w, i=i: SEDS(K, random_state=args.seed, init="lpvds",
                                                             mixture_weight=w, max_iter=i))
              for w in map(float, args.weights.split(",")) for i in map(int, args.iters.split(","))}
    makers["LPVDS"] = lambda: LPVDS(K, random_state=args.seed)
    if have_cvxpy():
        makers["LPV-DS (cvxpy)"] = lambda: CvxpyLPVDS(K, random_state=args.seed)
    else:
        print("cvxpy is not installed (pip install -e '.[bench]'): no LPV-DS (cvxpy) row")
    ds, names = load_lasa()
    res = {m: [] for m in makers}
    for name in names:
        data = getattr(ds, name)
        trajs = [d.pos.T[::STEP] for d in data.demos[:3]]
        vels = [d.vel.T[::STEP] for d in data.demos[:3]]
        X, V = data.demos[3].pos.T[::STEP], data.demos[3].vel.T[::STEP]
        for m, make in makers.items():
            t0 = time.perf_counter()
            model = make().fit(trajs, vels)
            t = time.perf_counter() - t0
            res[m].append((float(np.sqrt(np.mean(np.sum((model.predict(X) - V) ** 2, axis=1)))), t))
        print(f"  {name}", file=sys.stderr, flush=True)
    print(f"LASA, K={K}, seed={args.seed}, train demos 0-2, validate on demo 3")
    for m, r in res.items():
        a = np.array(r)
        print(f"{m:<22} mean validation vRMSE {a[:, 0].mean():6.3f}   median fit {np.median(a[:, 1]) * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()
