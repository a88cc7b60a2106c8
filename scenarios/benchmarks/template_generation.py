#!/usr/bin/env python3
"""Benchmark of template generation (issue 3): the paper's sphere case P(16, R) and a
dim = 64 image, both algorithms. Prints spheres, volume error, surface deviation and the
generation time of each (wall time of the whole build: placement, both mass properties and
the quality report).

    .venv/bin/python scenarios/benchmarks/template_generation.py [--dims 16 64]
"""
from __future__ import annotations

import argparse
import time

import clumpdem as cd


def main() -> None:
    ap = argparse.ArgumentParser(description="template generation benchmark")
    ap.add_argument("--dims", type=int, nargs="+", default=[16, 64])
    ap.add_argument("--sparsity", type=float, nargs="+", default=[30.0, 85.0])
    ap.add_argument("--algorithms", nargs="+", default=["medial", "surface"])
    ap.add_argument("--mass-accuracy", type=int, default=7)
    args = ap.parse_args()

    mat = cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0)
    print(f"{'dim':>4} {'R':>5} {'algorithm':>9} {'spheres':>8} {'vol_err':>9} {'dev_rms/r':>9} "
          f"{'smooth':>7} {'gen_s':>7} {'wall_s':>7}")
    for dim in args.dims:
        for algorithm in args.algorithms:
            for sparsity in args.sparsity:
                start = time.perf_counter()
                t = cd.Template.sphere_clump(radius=0.03, material=mat, dim=dim, sparsity=sparsity,
                                             algorithm=algorithm, mass_accuracy=args.mass_accuracy)
                wall = time.perf_counter() - start
                r = t.report()
                print(f"{dim:>4} {sparsity:>5g} {algorithm:>9} {t.n_spheres:>8} {r['volume_error']:>+9.4f} "
                      f"{r['surface_deviation_rms'] / 0.03:>9.4f} {r['smoothness']:>7.4f} "
                      f"{r['generation_time']:>7.3f} {wall:>7.3f}")


if __name__ == "__main__":
    main()
