#!/usr/bin/env python3
"""Benchmark settle_spheres (../shared/benchmarks/settle_spheres/README.md), clumpdem's version.

40 x 40 x nz spheres (R = 1 mm, rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5) on a
simple cubic lattice of spacing 2.2 mm (centres at (i + 1/2) 2.2 mm) fall onto a floor at z = 0
inside four side walls at x, y = 0 and 88 mm (the same material), dt = 5e-6 s, velocity
components uniform in [-0.01, 0.01] m/s. Prints the figure of merit, sphere-steps per second
of the stepping loop alone (setup excluded, as for the peers), and peak resident memory.

    .venv/bin/python scenarios/benchmarks/settle_spheres.py --nz 10 --steps 10000
    .venv/bin/python scenarios/benchmarks/settle_spheres.py --nz 40 --steps 2500
    .venv/bin/python scenarios/benchmarks/settle_spheres.py --nz 10 --steps 10000 --rolling-model epsd

--rolling-model cdt|epsd (--rolling-friction, default 0.1) adds rolling resistance to the one
material pair (spheres and walls); the default none leaves the law and the output as before.

Side by side with LIGGGHTS and LAMMPS: scenarios/benchmarks/compare.py --case settle_spheres.
"""
from __future__ import annotations

import _common

_common.threads_from_argv()  # OMP_NUM_THREADS before the compiled module loads
import clumpdem as cd  # noqa: E402

SPACING = 2.2e-3
RADIUS = _common.RADIUS


def build(nx: int, nz: int, seed: int = 1, broadphase: str = "grid", interaction: dict | None = None) -> cd.World:
    mat = _common.glass(cd)
    world = _common.new_world(cd, mat, nx * SPACING, broadphase, interaction)
    ball = cd.Template.sphere(radius=RADIUS, material=mat)
    _common.fill_lattice(world, ball, nx, nz, SPACING, seed)
    _common.finish_setup(world)
    return world


def main() -> None:
    args = _common.parse_args("settle_spheres benchmark", nx=40, nz=10)
    rss0 = _common.peak_rss_bytes()
    world = build(args.nx, args.nz, broadphase=args.broadphase, interaction=_common.rolling_keywords(args))
    loop = _common.timed_loop(world, args.steps)
    _common.report("settle_spheres", world, args.steps, loop, rss0, head_extra=_common.rolling_head(args))


if __name__ == "__main__":
    main()
