#include <clumpdem/bullet_broadphase.hpp>
#include <clumpdem/hdf5_writer.hpp>
#include <clumpdem/world.hpp>
#include <iostream>
using namespace clumpdem;

int main(int argc, char** argv) {
  const Material soft = Material::make(1e5, 0.3, 500.0, "soft"), steel = Material::make(1e11, 0.3, 7800.0, "steel");
  World world(Vec3(0, 0, -9.81));
  world.set_broadphase(std::make_unique<BulletBroadPhase>());
  world.set_interaction(soft, soft, Interaction::from_restitution(0.9, 0.5));
  world.set_interaction(soft, steel, Interaction::from_restitution(0.9, 0.5));
  world.add_box(Vec3(-2, -2, 0), Vec3(2, 2, 4), steel);
  const auto ball = Template::sphere(0.03, soft);
  world.add_body(ball, Vec3(-1, 0, 0.5), quat_identity(), Vec3(2, 0, 0));
  world.add_writer(std::make_shared<Hdf5Writer>(argc > 1 ? argv[1] : "ball.h5", /*overwrite=*/true), 1e-2);
  world.set_dt(1e-5);
  world.run(0.5);
  std::cout << "t = " << world.time() << " s, x = " << world.body_position()[0].transpose() << " m\n";
}
