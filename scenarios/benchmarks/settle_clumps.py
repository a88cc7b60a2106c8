#!/usr/bin/env python3
"""Benchmark settle_clumps (../shared/benchmarks/settle_clumps/README.md), clumpdem's version.

20 x 20 x nz rigid clumps of 8 overlapping spheres (R = 1 mm, member centres at (+-0.6 mm)^3
around the clump centre) with their centres on a cubic lattice of spacing 3.6 mm (centres at
(i + 1/2) 3.6 mm, so the lowest clump is 0.2 mm above the floor) fall onto a floor at z = 0
inside four side walls at x, y = 0 and 72 mm. Same material and walls as settle_spheres
(rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5), dt = 5e-6 s, every velocity
component of each clump uniform in [-0.01, 0.01] m/s, no initial spin.

Mass properties as the peers YADE (appendClumped) and LAMMPS (fix rigid/small): summed over the
member spheres, overlaps counted twice (m = 8.38e-5 kg; mass_from="naive_sum"). LIGGGHTS
integrates the union instead (5.84e-5 kg).

Prints the lines of settle_spheres.py plus clump_steps_per_s; contacts_per_sphere counts
contacts between spheres of different clumps (walls excluded), per sphere.

    .venv/bin/python scenarios/benchmarks/settle_clumps.py --nz 5 --steps 10000
    .venv/bin/python scenarios/benchmarks/settle_clumps.py --nz 20 --steps 2000

--rolling-model cdt|epsd (--rolling-friction, default 0.1): as in settle_spheres.py.

Side by side with LIGGGHTS and LAMMPS: scenarios/benchmarks/compare.py --case settle_clumps.
"""
from __future__ import annotations

import numpy as np

import _common

_common.threads_from_argv()  # OMP_NUM_THREADS before the compiled module loads
import clumpdem as cd  # noqa: E402

SPACING = 3.6e-3   # clump lattice
HALF = 0.6e-3      # member centres at +-HALF from the clump centre
RADIUS = _common.RADIUS


def clump_template(mat) -> cd.Template:
    centers = np.array([[sx, sy, sz] for sx in (-HALF, HALF) for sy in (-HALF, HALF) for sz in (-HALF, HALF)])
    t = cd.Template.from_spheres(centers, [RADIUS] * 8, mat, mass_from="naive_sum")
    # Cubic symmetry: the principal frame is the input frame, so the identity orientation puts the
    # members on the axes as the peers do.
    assert np.allclose(t.input_rotation, np.eye(3)) and np.allclose(t.input_center_of_mass, 0, atol=1e-12)
    return t


def build(nx: int, nz: int, seed: int = 1, broadphase: str = "grid", interaction: dict | None = None) -> cd.World:
    mat = _common.glass(cd)
    world = _common.new_world(cd, mat, nx * SPACING, broadphase, interaction)
    clump = clump_template(mat)
    _common.fill_lattice(world, clump, nx, nz, SPACING, seed)
    _common.finish_setup(world)
    return world


def main() -> None:
    args = _common.parse_args("settle_clumps benchmark", nx=20, nz=5)
    rss0 = _common.peak_rss_bytes()
    world = build(args.nx, args.nz, broadphase=args.broadphase, interaction=_common.rolling_keywords(args))
    loop = _common.timed_loop(world, args.steps)
    _common.report("settle_clumps", world, args.steps, loop, rss0, clumps=True, head_extra=_common.rolling_head(args))


if __name__ == "__main__":
    main()
