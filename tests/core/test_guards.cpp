// The World's run-time guards (issue 12; docs/method.md "Run-time guards"): non-finite forces
// and states, the damped time-step limit, initial and growing overlaps, the domain box, the
// scene's scales, the thread cap, interrupts, quaternions, step counts and material names.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>

#include "clumpdem/world.hpp"
#include "test_util.hpp"

using namespace clumpdem;
using clumpdem_test::throws_with;

namespace {

// Counts the writer calls (and can set an interrupt flag at a given frame).
struct CountingWriter : Writer {
  int frames = 0, flushes = 0, ends = 0;
  std::atomic<int>* flag = nullptr;
  int raise_at = -1;
  void begin(const WorldModel&, const WorldState&) override {}
  void write_frame(const WorldModel&, const WorldState&) override {
    if (flag && frames == raise_at) flag->store(15);
    ++frames;
  }
  void flush(const WorldModel&, const WorldState&) override { ++flushes; }
  void end(const WorldModel&, const WorldState&) override { ++ends; }
};

const Material& glass() {
  static const Material m = Material::make(6.3e10, 0.2, 2500.0, "glass");
  return m;
}
const Material& floor_material() {
  static const Material m = Material::rigid("floor");
  return m;
}

// A ball of radius r at height z above a floor at z = 0, falling at v, with the given damping.
std::unique_ptr<World> ball_on_floor(double r, double z, double v, double zeta, const Vec3& g = Vec3(0, 0, -9.81)) {
  auto w = std::make_unique<World>(g);
  w->set_interaction(glass(), floor_material(), Interaction::from_damping_ratio(zeta, 0.0));
  w->set_interaction(glass(), glass(), Interaction::from_damping_ratio(zeta, 0.0));
  w->add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
  w->add_body(Template::sphere(r, glass()), Vec3(0, 0, z), quat_identity(), Vec3(0, 0, -v));
  return w;
}

bool state_finite(const World& w) {
  for (int b = 0; b < w.n_bodies(); ++b)
    if (!w.body_position()[b].allFinite() || !w.body_velocity()[b].allFinite() ||
        !w.body_angular_momentum()[b].allFinite() || !w.body_orientation()[b].allFinite())
      return false;
  return true;
}

double limit(double zeta) { return 2.0 / (std::sqrt(1.0 + 4.0 * zeta * zeta) + 2.0 * zeta); }

}  // namespace

// --- non-finite values ---------------------------------------------------------------------------

// A ball held between two walls (always in contact) with a damping ratio of 1000 at 5 x the
// bound (check_time_step off) grows without limit; the guard stops at the step whose forces
// are not finite, with a finite state and the writer flushed, for the grid and the brute-force
// broadphase alike. Without the guard the brute-force run goes on with a non-finite state.
std::unique_ptr<World> trapped_ball(double zeta, bool brute, bool guard) {
  auto w = std::make_unique<World>(Vec3::Zero());
  w->set_interaction(glass(), floor_material(), Interaction::from_damping_ratio(zeta, 0.0));
  w->add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
  w->add_plane(Vec3(0, 0, 0.0199), Vec3(0, 0, -1), floor_material());
  w->add_body(Template::sphere(0.01, glass()), Vec3(0, 0, 0.00995), quat_identity(), Vec3(0, 0, -0.01));
  if (brute) w->set_broadphase(std::make_unique<BruteForceBroadPhase>());
  w->check_time_step = false;
  w->check_finite = guard;
  w->set_dt(5.0 * w->stability_bound());
  return w;
}

TEST(Guards, NonFiniteForcesStopTheRunWithEachBroadphase) {
  for (const bool brute : {false, true}) {
    auto w = trapped_ball(1000.0, brute, true);
    auto writer = std::make_shared<CountingWriter>();
    w->add_writer(writer, 1.0);
    long at = -1;
    try {
      w->step(100000);
    } catch (const NonFiniteError& e) {
      at = e.step;
      EXPECT_EQ(e.body, 0);
      const std::string msg = e.what();
      EXPECT_NE(msg.find("non-finite force on body 0 at step " + std::to_string(e.step)), std::string::npos) << msg;
      EXPECT_NE(msg.find("exceeds the stability bound"), std::string::npos) << msg;
      EXPECT_NE(msg.find("check_finite = false"), std::string::npos) << msg;
    }
    ASSERT_GT(at, 1) << (brute ? "brute_force" : "grid");
    EXPECT_LT(at, 100000);
    // The configuration of the failing step is kept (finite), its time and count those of the
    // last complete step.
    EXPECT_EQ(w->step_count(), at - 1);
    EXPECT_TRUE(state_finite(*w));
    EXPECT_EQ(writer->flushes, 1);
    if (brute) {
      auto off = trapped_ball(1000.0, true, false);
      EXPECT_NO_THROW(off->step(5000));
      EXPECT_FALSE(state_finite(*off));
    } else {
      // The grid without the guard: a NaN displacement makes a rebuild due (it used to suppress
      // them), and the grid refuses the boxes.
      auto off = trapped_ball(1000.0, false, false);
      EXPECT_TRUE(throws_with([&] { off->step(5000); }, {"not finite"}));
    }
  }
}

// Coincident centres: refused as an initial overlap of 2 radii, and named.
TEST(Guards, CoincidentCentresNamedAsTheCause) {
  World w(Vec3::Zero());
  w.set_interaction(glass(), glass(), Interaction::from_restitution(0.5, 0.3));
  const auto ball = Template::sphere(0.01, glass());
  w.add_body(ball, Vec3::Zero());
  w.add_body(ball, Vec3::Zero());
  EXPECT_TRUE(throws_with([&] { w.step(1); }, {"coincident sphere centres", "allow_initial_overlap"}));
  EXPECT_EQ(w.step_count(), 0);
  w.allow_initial_overlap = true;  // on purpose: the contact law takes a fallback normal
  EXPECT_NO_THROW(w.step(1));
  EXPECT_NE(w.warnings().at(0).find("coincident"), std::string::npos);
}

// --- the time step ------------------------------------------------------------------------------

// The damped limit against its closed form: the bound is min(0.2 T_R, limit(zeta) / w) with w of
// Hertz at 0.1 R against a rigid wall on half the mass; written here from the formulas.
TEST(Guards, DampedTimeStepLimitMatchesClosedForm) {
  const double r = 0.01, e = 6.3e10, nu = 0.2, rho = 2500.0;
  const double mass = 4.0 / 3.0 * M_PI * r * r * r * rho;
  const double g = e / (2.0 * (1.0 + nu));
  const double rayleigh = M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
  const double w_ref = std::sqrt(2.0 * e / (1.0 - nu * nu) * r * std::sqrt(0.1) / (0.5 * mass));
  for (const double zeta : {0.0, 0.3, 0.6, 1.0, 2.0, 50.0, 1000.0, 1e10}) {
    auto w = ball_on_floor(r, 0.05, 0.0, zeta);
    const double expected = std::min(0.2 * rayleigh, zeta > 0 ? limit(zeta) / w_ref : 1e300);
    EXPECT_NEAR(w->stability_bound(), expected, 1e-12 * expected) << "zeta " << zeta;
    EXPECT_GT(w->dt(), 0.0);
    EXPECT_LE(w->dt(), w->stability_bound());
  }
  // The check refuses a step the undamped bound accepted.
  auto w = ball_on_floor(r, 0.05, 0.0, 50.0);
  w->set_dt(0.5 * 0.2 * rayleigh);
  EXPECT_TRUE(throws_with([&] { w->step(1); }, {"exceeds the stability bound", "damping ratio 50"}));
}

// The derivation itself, on the engine's integrator: a ball between two hooke walls (a linear
// oscillator of stiffness 2 k and damping 2 x 2 zeta sqrt(m k), so w = sqrt(2 k / m) and the
// ratio sqrt(2) zeta) decays below limit / w and grows above it.
TEST(Guards, DampedLimitSeparatesStableFromUnstableSteps) {
  for (const double zeta : {0.5, 5.0, 50.0}) {
    const double r = 0.01, k = 1e5;
    auto make = [&](double factor) {
      auto w = std::make_unique<World>(Vec3::Zero());
      Interaction it = Interaction::from_damping_ratio(zeta, 0.0);
      it.set_model("normal", "hooke").set("normal_stiffness", k);
      w->set_interaction(glass(), floor_material(), it);
      w->add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
      w->add_plane(Vec3(0, 0, 1.9 * r), Vec3(0, 0, -1), floor_material());
      const auto ball = Template::sphere(r, glass());
      w->add_body(ball, Vec3(0, 0, 0.95 * r), quat_identity(), Vec3(0, 0, -0.01));
      w->allow_initial_overlap = true;
      w->check_time_step = false;
      w->check_finite = false;
      const double omega = std::sqrt(2.0 * k / ball->mass());
      w->set_dt(factor * limit(std::sqrt(2.0) * zeta) / omega);
      return w;
    };
    auto stable = make(0.95), unstable = make(1.05);
    const double e0 = stable->kinetic_energy();
    stable->step(3000);
    unstable->step(3000);
    // Measured: the stable runs decay below 1e-8 e0; the unstable ones gain 9.5, 220 and 28 x e0
    // (growing until the ball leaves a wall).
    EXPECT_LT(stable->kinetic_energy(), 1e-6 * e0) << "zeta " << zeta;
    EXPECT_TRUE(!state_finite(*unstable) || unstable->kinetic_energy() > 2.0 * e0) << "zeta " << zeta;
  }
}

// An impact at the accepted bound does not gain energy (Hertz, damping ratios 50 and 1000).
TEST(Guards, ImpactAtTheBoundGainsNoEnergy) {
  for (const double zeta : {0.0, 1.0, 50.0, 1000.0}) {
    auto w = ball_on_floor(0.01, 0.01, 1.0, zeta, Vec3::Zero());
    w->set_dt(w->stability_bound());
    const double e0 = w->kinetic_energy();
    ASSERT_NO_THROW(w->run(2e-4));
    // Undamped, the leapfrog's energy error at the bound (measured +0.06 %); damped, a loss.
    EXPECT_LE(w->kinetic_energy(), e0 * (zeta == 0.0 ? 1.01 : 1.0)) << "zeta " << zeta;
  }
}

TEST(Guards, ZeroStabilityBoundIsRefused) {
  const Material odd = Material::make(1e300, 0.3, 1e-300, "odd");
  World w(Vec3::Zero());
  w.add_body(Template::sphere(0.01, odd), Vec3::Zero());
  EXPECT_EQ(w.stability_bound(), 0.0);
  EXPECT_TRUE(throws_with([&] { w.step(1); }, {"stability bound is 0 s", "Young's modulus and density"}));
  EXPECT_TRUE(throws_with([&] { w.run(1.0); }, {"no usable time step"}));
}

// --- initial and growing overlaps ---------------------------------------------------------------

TEST(Guards, InitialOverlapsReportedAndRefused) {
  const auto ball = Template::sphere(0.01, glass());
  auto pair = [&](double distance) {
    auto w = std::make_unique<World>(Vec3::Zero());
    w->set_interaction(glass(), glass(), Interaction::from_restitution(0.5, 0.3));
    w->add_body(ball, Vec3::Zero());
    w->add_body(ball, Vec3(distance, 0, 0));
    return w;
  };
  // 1.9 radii of overlap.
  auto deep = pair(0.001);
  EXPECT_TRUE(
      throws_with([&] { deep->step(1); }, {"1 overlapping pair", "1.9 x the smaller radius", "bodies 0 and 1"}));
  EXPECT_EQ(deep->step_count(), 0);
  deep->allow_initial_overlap = true;
  EXPECT_NO_THROW(deep->step(1));
  ASSERT_EQ(deep->warnings().size(), 1u);
  EXPECT_NE(deep->warnings()[0].find("1.9 x"), std::string::npos);
  // 5 %: accepted with a report; the threshold is changeable.
  auto slight = pair(0.0195);
  EXPECT_NO_THROW(slight->step(1));
  EXPECT_NE(slight->warnings().at(0).find("0.05 x the smaller radius"), std::string::npos);
  auto strict = pair(0.0195);
  strict->max_initial_overlap = 0.01;
  EXPECT_TRUE(throws_with([&] { strict->step(1); }, {"max_initial_overlap = 0.01"}));
  // A sphere of 30 mm radius with its centre 1 mm above a plane.
  World w(Vec3(0, 0, -9.81));
  w.set_interaction(glass(), floor_material(), Interaction::from_restitution(0.5, 0.3));
  w.add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
  w.add_body(Template::sphere(0.03, glass()), Vec3(0, 0, 0.001));
  EXPECT_TRUE(throws_with([&] { w.step(1); }, {"0.9667 x", "body 0 and wall 0"}));
}

// 2,000 balls at random in a box: the count reported is the count of overlapping pairs found
// here by all pairs.
TEST(Guards, RandomBallsOverlapCountMatchesAllPairs) {
  World w(Vec3::Zero());
  w.set_interaction(glass(), glass(), Interaction::from_restitution(0.5, 0.3));
  const double r = 0.005;
  const auto ball = Template::sphere(r, glass());
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 0.3);
  std::vector<Vec3> x;
  for (int i = 0; i < 2000; ++i) {
    x.emplace_back(u(rng), u(rng), u(rng));
    w.add_body(ball, x.back());
  }
  long pairs = 0;
  for (int i = 0; i < 2000; ++i)
    for (int j = i + 1; j < 2000; ++j) pairs += (x[i] - x[j]).norm() < 2 * r;
  ASSERT_GT(pairs, 100);
  EXPECT_TRUE(throws_with([&] { w.step(1); }, {std::to_string(pairs) + " overlapping pairs"}));
}

TEST(Guards, GrowingOverlapIsWarnedOnceWithAStepEstimate) {
  // A soft ball dropped fast: its overlap with the floor passes 5 % of the radius.
  const Material soft = Material::make(1e6, 0.3, 1000.0, "soft");
  World w(Vec3::Zero());
  w.set_interaction(soft, floor_material(), Interaction::from_restitution(0.9, 0.0));
  w.add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
  w.add_body(Template::sphere(0.01, soft), Vec3(0, 0, 0.0105), quat_identity(), Vec3(0, 0, -5.0));
  w.guard_interval = 1;
  w.run(0.004);
  ASSERT_EQ(w.warnings().size(), 1u);
  EXPECT_NE(w.warnings()[0].find("overlap of body 0 and wall 0"), std::string::npos) << w.warnings()[0];
  EXPECT_NE(w.warnings()[0].find("dt <= "), std::string::npos) << w.warnings()[0];
  EXPECT_EQ(w.take_new_warnings().size(), 1u);
  EXPECT_TRUE(w.take_new_warnings().empty());
  World quiet(Vec3::Zero());
  quiet.warn_overlap = false;
  quiet.set_interaction(soft, floor_material(), Interaction::from_restitution(0.9, 0.0));
  quiet.add_plane(Vec3::Zero(), Vec3(0, 0, 1), floor_material());
  quiet.add_body(Template::sphere(0.01, soft), Vec3(0, 0, 0.0105), quat_identity(), Vec3(0, 0, -5.0));
  quiet.run(0.004);
  EXPECT_TRUE(quiet.warnings().empty());
}

// --- the domain box -----------------------------------------------------------------------------

TEST(Guards, DomainBoxLostBodies) {
  auto falling = [](LostBodies mode) {
    auto w = std::make_unique<World>(Vec3(0, 0, -9.81));
    w->set_interaction(glass(), glass(), Interaction::from_restitution(0.5, 0.3));
    const auto ball = Template::sphere(0.01, glass());
    w->add_body(ball, Vec3(0, 0, 0));
    w->add_body(ball, Vec3(1, 0, 0));
    w->set_external_load(1, Vec3(0, 0, 9.81 * ball->mass()), Vec3::Zero());  // floats
    w->set_domain(Vec3(-1, -1, -0.1), Vec3(2, 1, 1), mode);
    w->guard_interval = 10;
    w->check_time_step = false;  // the bodies never touch
    w->set_dt(1e-4);
    return w;
  };
  auto err = falling(LostBodies::error);
  EXPECT_TRUE(
      throws_with<std::runtime_error>([&] { err->run(0.5); }, {"body 0 left the domain box", "writers flushed"}));
  EXPECT_EQ(err->lost_bodies(), 1);
  EXPECT_LT(err->time(), 0.2);
  EXPECT_EQ(err->step_count() % 10, 0);  // at the end of the step that found it
  auto warn = falling(LostBodies::warn);
  warn->run(0.5);
  EXPECT_EQ(warn->lost_bodies(), 1);
  EXPECT_EQ(warn->lost_body_ids(), std::vector<int>{0});
  EXPECT_LT(warn->body_position()[0][2], -1.0);  // went on falling
  auto frozen = falling(LostBodies::freeze);
  frozen->run(0.3);
  const Vec3 at = frozen->body_position()[0];
  EXPECT_LT(at[2], -0.1);
  EXPECT_GT(at[2], -0.2);
  frozen->run(0.3);
  EXPECT_EQ(frozen->body_position()[0], at);
  EXPECT_EQ(frozen->body_velocity()[0], Vec3::Zero());
  EXPECT_EQ(frozen->lost_bodies(), 1);
  EXPECT_NEAR(frozen->body_position()[1][2], 0.0, 1e-9);  // the other body floats on
  EXPECT_TRUE(
      throws_with([&] { frozen->set_domain(Vec3(1, 0, 0), Vec3(0, 1, 1), LostBodies::warn); }, {"lower < upper"}));
}

// --- scales --------------------------------------------------------------------------------------

TEST(Guards, ImplausibleScalesAreWarningsOnly) {
  auto count = [](const Vec3& g, double radius, bool check) {
    World w(g);
    w.check_scales = check;
    w.add_body(Template::sphere(radius, glass()), Vec3::Zero());
    w.step(1);
    return w.warnings();
  };
  EXPECT_TRUE(count(Vec3(0, 0, -9.81), 0.001, true).empty());
  const auto g = count(Vec3(0, 0, -9810), 0.001, true);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NE(g[0].find("1000 x Earth's"), std::string::npos) << g[0];
  const auto big = count(Vec3(0, 0, -9.81), 1.0, true);
  ASSERT_EQ(big.size(), 1u);
  EXPECT_NE(big[0].find("check the length unit"), std::string::npos) << big[0];
  EXPECT_TRUE(count(Vec3(0, 0, -9810), 1.0, false).empty());
}

// --- threads, interrupts, edge cases ------------------------------------------------------------

TEST(Guards, ThreadCap) {
  auto w = ball_on_floor(0.01, 0.05, 0.0, 0.1);
  w->threads = 100000;
  EXPECT_TRUE(throws_with([&] { w->step(1); }, {"threads = 100000", "cap"}));
  if (!World::has_openmp()) GTEST_SKIP() << "built without OpenMP";
  EXPECT_GE(World::max_threads(), 4);
  w->threads = 3;
  EXPECT_NO_THROW(w->step(10));
}

TEST(Guards, ThreadDefaultFromTheEnvironment) {
  const char* before = std::getenv("CLUMPDEM_THREADS");
  const std::string saved = before ? before : "";
  ::unsetenv("CLUMPDEM_THREADS");
  EXPECT_EQ(World::default_threads(), 1);
  EXPECT_EQ(World().threads, 1);
  ::setenv("CLUMPDEM_THREADS", "", 1);
  EXPECT_EQ(World().threads, 1);
  ::setenv("CLUMPDEM_THREADS", "3", 1);
  EXPECT_EQ(World().threads, 3);
  for (const char* bad : {"0", "-2", "two", "2x", "99999999999", "1.5"}) {
    ::setenv("CLUMPDEM_THREADS", bad, 1);
    EXPECT_TRUE(throws_with([] { World w; }, {"CLUMPDEM_THREADS", bad, "not a thread count"})) << bad;
  }
  if (before)
    ::setenv("CLUMPDEM_THREADS", saved.c_str(), 1);
  else
    ::unsetenv("CLUMPDEM_THREADS");
}

TEST(Guards, InterruptStopsAtAStepBoundaryAndFlushes) {
  auto w = ball_on_floor(0.01, 0.05, 0.0, 0.1);
  w->set_dt(1e-6);
  std::atomic<int> flag{0};
  auto writer = std::make_shared<CountingWriter>();
  writer->flag = &flag;
  writer->raise_at = 3;
  w->add_writer(writer, 1e-4);  // a frame every 100 steps
  w->set_interrupt_flag(&flag);
  try {
    w->step(100000);
    FAIL() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal, 15);
    EXPECT_NE(std::string(e.what()).find("at step 301"), std::string::npos) << e.what();
  }
  EXPECT_EQ(w->step_count(), 301);  // the flag is polled once per step
  EXPECT_EQ(writer->flushes, 1);
  flag = 0;
  EXPECT_NO_THROW(w->step(10));
}

TEST(Guards, QuaternionsNormalisedWithoutOverflow) {
  World w(Vec3::Zero());
  const auto ball = Template::sphere(0.01, glass());
  w.add_body(ball, Vec3::Zero(), Quat(1e200, 1e200, 0, 0));
  w.add_body(ball, Vec3(1, 0, 0), Quat(0, 0, 1e-200, 0));
  EXPECT_NEAR(w.body_orientation()[0][0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(w.body_orientation()[0][1], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(w.body_orientation()[1], Quat(0, 0, 1, 0));
  EXPECT_TRUE(throws_with([&] { w.add_body(ball, Vec3::Zero(), Quat(0, 0, 0, 0)); }, {"non-zero quaternion"}));
  EXPECT_TRUE(throws_with([&] { w.add_body(ball, Vec3::Zero(), Quat(INFINITY, 0, 0, 0)); }, {"finite"}));
}

TEST(Guards, StepCountsWithoutOverflow) {
  auto w = ball_on_floor(0.01, 0.05, 0.0, 0.1);
  w->set_dt(1e-3);
  EXPECT_EQ(w->steps_for(1.0), 1000);
  EXPECT_EQ(w->steps_for(0.0), 0);
  w->set_dt(1e-300);
  EXPECT_TRUE(throws_with([&] { w->run(1.0); }, {"1e+300 steps", "2^53"}));
  EXPECT_TRUE(throws_with([&] { w->run(-1.0); }, {"duration must be >= 0"}));
}

TEST(Guards, NulInMaterialNameRefused) {
  EXPECT_TRUE(throws_with([] { Material::make(1e9, 0.3, 1000.0, std::string("gla\0ss", 6)); }, {"NUL byte"}));
}
