import clumpdem as cd

soft = cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0, name="soft")
steel = cd.Material(young_modulus=1e11, poisson_ratio=0.3, density=7800.0, name="steel")
world = cd.World(gravity=(0, 0, -9.81))
world.set_interaction(soft, soft, restitution=0.9, friction=0.5)
world.set_interaction(soft, steel, restitution=0.9, friction=0.5)
world.add_box(lower=(-2, -2, 0), upper=(2, 2, 4), material=steel)
ball = cd.Template.sphere(radius=0.03, material=soft)
a = world.add_body(ball, position=(-1, 0, 0.5), velocity=(2, 0, 0))
b = world.add_body(ball, position=(1, 0, 0.5), velocity=(-2, 0, 0))
world.dt = 1e-5
world.record("quickstart.h5", every=1e-3, overwrite=True)
world.run(duration=1.0)
print(world.time, world.body_position[a], world.kinetic_energy())
