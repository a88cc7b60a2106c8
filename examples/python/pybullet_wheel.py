"""A motor-driven pybullet wheel rolling on a bed of clumpdem grains: the two-way coupling of
examples/cpp/bullet_coupling.cpp done at the Python level (docs/method.md "Coupling with Bullet
rigid bodies"). Needs pybullet (pip install pybullet; not a dependency of clumpdem or its tests).

pybullet: a multibody on a fixed base, two prismatic joints (x, z) carrying a chassis, and the
wheel on a revolute joint about y driven by a velocity motor. clumpdem: ~800 spheres in a box;
the wheel is a moving mesh wall (its cylinder triangulated in its centre-of-mass frame).
Each coupled step, as BulletCoupling::step does in C++:
  1. the wall moves from its pose to the wheel's predicted one (x + H v, exp(H w) q) at constant
     velocity and angular velocity while clumpdem runs H / dt steps, the wall's force and torque
     (about its moving centre of mass) summed with velocity Verlet's weights (1/2 at both ends);
  2. the averages go to the wheel (applyExternalForce at the COM, applyExternalTorque) and
     pybullet steps once by H.

Usage: python pybullet_wheel.py [--short]   (--short: 0.2 s of rolling instead of 1 s)
"""
import sys
import warnings

import numpy as np
import pybullet as pb

import clumpdem as cd

SHORT = "--short" in sys.argv[1:]
G, R_GRAIN = 9.81, 0.004
WHEEL_R, WHEEL_HALF_W, WHEEL_M, CHASSIS_M = 0.04, 0.015, 0.15, 0.05
H, DT = 1e-3, 2.5e-5  # pybullet step, clumpdem step (40 clumpdem steps per pybullet step)


def cylinder_mesh(radius, half_width, segments=32):
    """A closed cylinder about y, centred at the origin, outward normals: (vertices, triangles)."""
    phi = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(phi), np.zeros(segments), radius * np.sin(phi)], axis=1)
    front, back = ring + [0, half_width, 0], ring - [0, half_width, 0]
    v = np.vstack([front, back, [[0, half_width, 0], [0, -half_width, 0]]])
    cf, cb = 2 * segments, 2 * segments + 1
    tris = []
    for i in range(segments):
        j = (i + 1) % segments
        tris += [[i, segments + j, segments + i], [i, j, segments + j]]  # side
        tris += [[cf, j, i], [cb, segments + i, segments + j]]  # caps
    t = np.array(tris)
    # Orient every triangle outward (away from the axis on the side, along +-y on the caps).
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    centre = (a + b + c) / 3
    out = np.where(np.abs(centre[:, 1:2]) >= half_width - 1e-12, centre * [0, 1, 0], centre * [1, 0, 1])
    flip = np.einsum("ij,ij->i", n, out) < 0
    t[flip] = t[flip][:, [0, 2, 1]]
    return v, t


def quat_wxyz(q_xyzw):
    return np.array([q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]])


def quat_mul(a, b):  # (w, x, y, z)
    aw, av, bw, bv = a[0], a[1:], b[0], b[1:]
    return np.concatenate([[aw * bw - av @ bv], aw * bv + bw * av + np.cross(av, bv)])


def rotation_quat(phi):
    angle = np.linalg.norm(phi)
    if angle == 0:
        return np.array([1.0, 0, 0, 0])
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) / angle * phi])


def rotation_between(p, q):
    """The rotation vector from p to q (q = rotation_quat(phi) p)."""
    r = quat_mul(q, p * [1, -1, -1, -1])
    if r[0] < 0:
        r = -r
    s = np.linalg.norm(r[1:])
    return np.zeros(3) if s == 0 else 2 * np.arctan2(s, r[0]) / s * r[1:]


# --- the bed ------------------------------------------------------------------------------------
grain = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2000.0, name="grain")
steel = cd.Material.rigid(name="steel")
world = cd.World(gravity=(0, 0, -G))
world.overlap_warning = 0.15  # the soft grains (1e7 Pa, for a large step) overlap up to ~12 % under the wheel
for other in (grain, steel):
    world.set_interaction(grain, other, restitution=0.3, friction=0.5, rolling_model="cdt", rolling_friction=0.1)
world.add_box(lower=(-0.15, -0.03, 0.0), upper=(0.15, 0.03, 0.5), material=steel)
sphere = cd.Template.sphere(radius=R_GRAIN, material=grain)
rng = np.random.default_rng(7)
pitch = 2.2 * R_GRAIN
for k in range(4):
    for x in np.arange(-0.15 + 1.2 * R_GRAIN, 0.15 - 1.2 * R_GRAIN, pitch):
        for y in np.arange(-0.03 + 1.2 * R_GRAIN, 0.03 - 1.2 * R_GRAIN, pitch):
            jx, jy = rng.uniform(-0.1 * R_GRAIN, 0.1 * R_GRAIN, 2)
            world.add_body(sphere, position=(x + jx, y + jy, 1.2 * R_GRAIN + k * pitch))
world.dt = DT
world.run(duration=0.25)
tops = world.body_position[:, 2] + R_GRAIN
highest = tops.max()
surface = tops[tops > highest - 2 * R_GRAIN].mean()
print(f"bed: {world.body_position.shape[0]} grains, surface at z = {surface:.4f} m (highest grain top {highest:.4f} m)")

# --- pybullet: fixed base -> prismatic x -> prismatic z (chassis) -> revolute y (wheel) ----------
pb.connect(pb.DIRECT)
pb.setGravity(0, 0, -G)
pb.setTimeStep(H)
axle = [-0.08, 0.0, highest + WHEEL_R]
wheel_shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=WHEEL_R, height=2 * WHEEL_HALF_W,
                                      collisionFramePosition=[0, 0, 0],
                                      collisionFrameOrientation=pb.getQuaternionFromEuler([np.pi / 2, 0, 0]))
body = pb.createMultiBody(
    baseMass=0, basePosition=axle, linkMasses=[1e-3, CHASSIS_M, WHEEL_M],
    linkCollisionShapeIndices=[-1, -1, wheel_shape], linkVisualShapeIndices=[-1, -1, -1],
    linkPositions=[[0, 0, 0]] * 3, linkOrientations=[[0, 0, 0, 1]] * 3,
    linkInertialFramePositions=[[0, 0, 0]] * 3, linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
    linkParentIndices=[0, 1, 2], linkJointTypes=[pb.JOINT_PRISMATIC, pb.JOINT_PRISMATIC, pb.JOINT_REVOLUTE],
    linkJointAxis=[[1, 0, 0], [0, 0, 1], [0, 1, 0]])
WHEEL = 2  # link index
# The wheel's exact inertia (a solid cylinder about y), the slides' free, the motor at 5 rad/s.
i_axis, i_perp = 0.5 * WHEEL_M * WHEEL_R**2, WHEEL_M * (3 * WHEEL_R**2 + (2 * WHEEL_HALF_W) ** 2) / 12
pb.changeDynamics(body, WHEEL, localInertiaDiagonal=[i_perp, i_axis, i_perp])
for link in range(3):
    pb.changeDynamics(body, link, linearDamping=0, angularDamping=0, jointDamping=0)
pb.setJointMotorControl2(body, 0, pb.VELOCITY_CONTROL, force=0)
pb.setJointMotorControl2(body, 1, pb.VELOCITY_CONTROL, force=0)
pb.setJointMotorControl2(body, WHEEL, pb.VELOCITY_CONTROL, targetVelocity=5.0, force=0.5)


def wheel_state():
    s = pb.getLinkState(body, WHEEL, computeLinkVelocity=1, computeForwardKinematics=1)
    return np.array(s[0]), quat_wxyz(s[1]), np.array(s[6]), np.array(s[7])  # COM pose, velocities


# --- the coupling -------------------------------------------------------------------------------
vertices, triangles = cylinder_mesh(WHEEL_R, WHEEL_HALF_W)
x0, q0, _, _ = wheel_state()
wall = world.add_mesh(vertices=vertices, triangles=triangles, material=steel, position=x0, orientation=q0)
# Adding the wall re-runs the first-step guards, which report the settled bed's own small overlaps.
warnings.filterwarnings("ignore", message="initial overlaps")
substeps = round(H / world.dt)
assert abs(substeps * world.dt - H) <= 1e-9 * H
print(f"coupled: wheel as wall {wall} ({len(triangles)} triangles), {substeps} clumpdem steps per pybullet step")


def coupled_step():
    x, q, v, w = wheel_state()
    pose = world.wall_pose(wall)
    c, qw = np.asarray(pose["position"]), np.asarray(pose["orientation"])
    target = x + H * v
    turned = quat_mul(rotation_quat(H * w), q)
    world.set_wall_motion(wall, velocity=(target - c) / H, angular_velocity=rotation_between(qw, turned) / H, center=c)
    f_sum, t_sum = np.zeros(3), np.zeros(3)
    for k in range(substeps + 1):
        world.step(0 if k == 0 else 1)  # step(0): the forces at the interval's start
        weight = 0.5 if k in (0, substeps) else 1.0
        com = np.asarray(world.wall_pose(wall)["position"])
        f_sum += weight * np.asarray(world.wall_force(wall))
        t_sum += weight * np.asarray(world.wall_torque(wall, about=com))
    force, torque = world.dt / H * f_sum, world.dt / H * t_sum
    xc = wheel_state()[0]
    pb.applyExternalForce(body, WHEEL, force.tolist(), xc.tolist(), pb.WORLD_FRAME)
    pb.applyExternalTorque(body, WHEEL, torque.tolist(), pb.WORLD_FRAME)
    pb.stepSimulation()
    return force


steps = 200 if SHORT else 1000
x_last, angle, angle_last = x0[0], 0.0, 0.0
for k in range(1, steps + 1):
    force = coupled_step()
    angle += wheel_state()[3][1] * H
    if k % (steps // 10) == 0:
        x = wheel_state()[0]
        span = steps // 10 * H
        v, w = (x[0] - x_last) / span, (angle - angle_last) / span
        slip = 1 - v / (w * WHEEL_R) if w != 0 else 0.0
        print(f"t = {k * H:.3f} s  x = {x[0] - x0[0]:+.4f} m  v = {v:+.4f} m/s  w = {w:+.3f} rad/s  slip = {slip:+.3f}  "
              f"sinkage = {surface + WHEEL_R - x[2]:.4f} m  F = ({force[0]:+.3f}, {force[1]:+.3f}, {force[2]:+.3f}) N")
        x_last, angle_last = x[0], angle
print(f"wheel + chassis weight {(WHEEL_M + CHASSIS_M + 1e-3) * G:.3f} N; grains' vertical force on the wheel "
      f"{force[2]:.3f} N")
pb.disconnect()
