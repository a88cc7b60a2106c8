"""The paper's clump experiments (method.md section 6, cases 2-4): the shared scene.

Box x, y in [-2, 2] m, z in [0, 4] m (steel: E = 1e11 Pa, nu = 0.3, rho = 7800 kg/m^3); two
bodies of radius 0.03 m (E = 1e5 Pa, nu = 0.3, rho = 500 kg/m^3) start at (-1, 0, 0.5) and
(1, 0, 0.5) at 2 m/s toward each other; e = 0.9 and mu = 0.5 for every contact unless stated,
dt = 1e-5 s. Same scene as scenarios/paper_two_spheres.py, with either body a clump.

The paper's clumps (its section 4, figure 3) are both clumps of the *sphere* of radius 0.03 m
on a dim = 16 grid: P2(16, 30) (sparsity 30, 1639 spheres in the paper) and P4(16, 85)
(sparsity 85, 747 spheres in the paper). P4 is called "aspherical" only because at the coarse
sparsity its surface no longer follows the sphere well. Here both are
``cd.Template.sphere_clump(dim=16, sparsity=R, mass_from="union", mass_accuracy=h)``: the mass
properties are those of the union of the member spheres at the paper's accuracy parameter h.

Placement convention: a clump is placed with its *input frame* (the grid frame of the voxelised
sphere, origin at the sphere's centre) at the start point, axes along the world's (or turned by
``turn``). The principal frame of a nearly isotropic clump is arbitrary, so the orientation
handed to the engine is ``turn @ input_rotation`` and the centre of mass is at
``start + turn @ input_center_of_mass`` (1e-8 m to 1e-5 m off the start point).
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

import clumpdem as cd

RADIUS = 0.03
STARTS = ((-1.0, 0.0, 0.5), (1.0, 0.0, 0.5))
VELOCITIES = ((2.0, 0.0, 0.0), (-2.0, 0.0, 0.0))

SOFT = cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0, name="soft")
STEEL = cd.Material(young_modulus=1e11, poisson_ratio=0.3, density=7800.0, name="steel")


def sphere() -> cd.Template:
    """The exact sphere (one member)."""
    return cd.Template.sphere(radius=RADIUS, material=SOFT)


def clump(sparsity: float = 30, h: int = 7, dim: int = 16) -> cd.Template:
    """The paper's P(dim, sparsity): the sphere as a clump, mass of the union at accuracy h."""
    return cd.Template.sphere_clump(radius=RADIUS, material=SOFT, dim=dim, sparsity=sparsity,
                                    mass_from="union", mass_accuracy=h)


def p2(h: int) -> cd.Template:
    """P2(16, 30)."""
    return clump(30, h)


def p4(h: int) -> cd.Template:
    """P4(16, 85)."""
    return clump(85, h)


def rotation_about(axis: str, degrees: float) -> np.ndarray:
    """Rotation matrix about a world axis ("x", "y" or "z")."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    i = "xyz".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    r = np.eye(3)
    r[j, j], r[j, k], r[k, j], r[k, k] = c, -s, s, c
    return r


def quaternion_from_matrix(r: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a proper rotation matrix (Shepperd's branch choice)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r)
    cands = [tr, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        w = 0.5 * math.sqrt(1.0 + tr)
        q = (w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w))
    else:
        i = k - 1
        j, l = (i + 1) % 3, (i + 2) % 3
        v = [0.0, 0.0, 0.0]
        v[i] = 0.5 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[l, l])
        s = 4 * v[i]
        v[j] = (r[j, i] + r[i, j]) / s
        v[l] = (r[l, i] + r[i, l]) / s
        w = (r[l, j] - r[j, l]) / s
        q = (w, v[0], v[1], v[2])
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    return q if q[0] >= 0 else tuple(-c for c in q)


def placement(template: cd.Template, start, turn: np.ndarray | None = None):
    """(position of the centre of mass, orientation) that put the template's input frame at
    ``start``, turned by ``turn`` (3x3, default identity)."""
    turn = np.eye(3) if turn is None else np.asarray(turn, dtype=float)
    rot = turn @ np.asarray(template.input_rotation)
    pos = np.asarray(start, dtype=float) + turn @ np.asarray(template.input_center_of_mass)
    return tuple(pos.tolist()), quaternion_from_matrix(rot)


def build_world(template_a: cd.Template, template_b: cd.Template, *,
                tangential_damping_ratio: float | None = None, friction: float = 0.5,
                restitution: float = 0.9, dt: float = 1e-5, turn_a=None, turn_b=None,
                broadphase: str = "grid", body_pair_damping: bool | None = None,
                filter_buried_contacts: bool | None = None) -> cd.World:
    """The paper's scene with body 0 = template_a at x = -1 and body 1 = template_b at x = +1.

    tangential_damping_ratio: zeta_t of the soft-soft and soft-steel interactions (None: the
    engine's default, equal to the normal ratio from e). turn_a / turn_b: 3x3 rotations of the
    bodies' input frames. body_pair_damping / filter_buried_contacts: the World flags (None:
    the engine's defaults, per-sphere damping and the filter on)."""
    world = cd.World(gravity=(0, 0, -9.81), broadphase=broadphase)
    # The paper's contacts are soft (E = 1e5 Pa) by design: overlaps reach about 15 % of the
    # radius, which the overlap warning (docs/method.md, run-time guards) would report.
    world.warn_overlap = False
    if body_pair_damping is not None:
        world.body_pair_damping = body_pair_damping
    if filter_buried_contacts is not None:
        world.filter_buried_contacts = filter_buried_contacts
    kw = dict(restitution=restitution, friction=friction)
    if tangential_damping_ratio is not None:
        kw["tangential_damping_ratio"] = tangential_damping_ratio
    world.set_interaction(SOFT, SOFT, **kw)
    world.set_interaction(SOFT, STEEL, **kw)
    world.add_box(lower=(-2, -2, 0), upper=(2, 2, 4), material=STEEL)
    for tpl, start, vel, turn in ((template_a, STARTS[0], VELOCITIES[0], turn_a),
                                  (template_b, STARTS[1], VELOCITIES[1], turn_b)):
        pos, q = placement(tpl, start, turn)
        world.add_body(tpl, position=pos, orientation=q, velocity=vel)
    world.dt = dt
    return world


def run_case(world: cd.World, out: str, duration: float, every: float = 1e-3) -> float:
    """Record to out + ".h5" every `every` s, run `duration` s; returns the wall time, s."""
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    world.record(out + ".h5", every=every, overwrite=True)
    start = time.perf_counter()
    world.run(duration=duration)
    wall = time.perf_counter() - start
    world.close()
    return wall


def load(h5_path: str):
    """(time (T), centre-of-mass positions (T, N, 3)) from a recording."""
    import h5py

    with h5py.File(h5_path, "r") as f:
        t = f["time"][:]
        p = f["body/position"][: len(t)]
    return t, p


def deviation(h5_a: str, h5_b: str) -> np.ndarray:
    """max over time and bodies of |x_a - x_b| per axis (2 bodies x 3 axes -> (2, 3)), over the
    frames both recordings hold."""
    ta, pa = load(h5_a)
    tb, pb = load(h5_b)
    n = min(len(ta), len(tb))
    if not np.allclose(ta[:n], tb[:n], rtol=0, atol=1e-9):
        raise ValueError("recordings have different frame times")
    return np.abs(pa[:n] - pb[:n]).max(axis=0)


def plot_runs(runs, png_path: str, title: str) -> None:
    """Centre-of-mass trajectories of several runs over each other: x-z plane and y(t).
    runs: list of (h5 path, label, line style)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_xz, ax_y) = plt.subplots(1, 2, figsize=(13, 4.8))
    colours = ["C0", "C3", "C2", "C1", "C4"]
    for k, (h5, label, style) in enumerate(runs):
        t, p = load(h5)
        for b in range(p.shape[1]):
            kw = dict(color=colours[k % len(colours)], ls=style, lw=1)
            lab = label if b == 0 else None
            ax_xz.plot(p[:, b, 0], p[:, b, 2], label=lab, **kw)
            ax_y.plot(t, p[:, b, 1], label=lab, **kw)
    ax_xz.set(xlabel="x, m", ylabel="z, m", title="centres of mass, x-z plane", xlim=(-2, 2))
    ax_y.set(xlabel="t, s", ylabel="y, m", title="y over time (both bodies)")
    for ax in (ax_xz, ax_y):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)


def add_common_args(ap) -> None:
    ap.add_argument("--duration", type=float, default=5.0, help="simulated time, s (default 5)")
    ap.add_argument("--dt", type=float, default=1e-5, help="time step, s")
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--every", type=float, default=1e-3, help="recording interval, s")
    ap.add_argument("--body-pair-damping", action="store_true",
                    help="World.body_pair_damping = True (default: per-sphere damping)")
    ap.add_argument("--no-buried-filter", action="store_true",
                    help="World.filter_buried_contacts = False (default: on)")


def world_kw(args) -> dict:
    """build_world keywords from the common arguments."""
    kw = dict(friction=args.friction, dt=args.dt)
    if args.body_pair_damping:
        kw["body_pair_damping"] = True
    if args.no_buried_filter:
        kw["filter_buried_contacts"] = False
    return kw


def sphere_reference(args):
    """Runs the two-sphere reference case of a script's arguments (--friction, --dt,
    --duration, --every, --out): returns the world keywords, the reference HDF5 path (without
    extension) and the plot list started with it."""
    kw = world_kw(args)
    ref = args.out + "_sphere"
    wall = run_case(build_world(sphere(), sphere(), **kw), ref, args.duration, args.every)
    print(f"two spheres: {args.duration:g} s simulated in {wall:.2f} s wall time")
    return kw, ref, [(ref + ".h5", "two spheres", "-")]


def print_deviation(dev: np.ndarray, names) -> None:
    """One line per body: its maximum deviation from the sphere run in x, y, z."""
    for b, name in enumerate(names):
        label = f" ({name})" if name else ""
        print(f"    body {b}{label}: max deviation x {dev[b, 0]:.3g} m, y {dev[b, 1]:.3g} m, z {dev[b, 2]:.3g} m")


def fmt_dev(d: np.ndarray) -> str:
    """'x .. y .. z ..' of the max over both bodies."""
    m = d.max(axis=0)
    return f"x {m[0]:.3g} m, y {m[1]:.3g} m, z {m[2]:.3g} m"
