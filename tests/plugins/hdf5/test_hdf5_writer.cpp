// Tests of the HDF5 trajectory writer: the file is read back with the HDF5 C API and compared
// exactly with the world's state at the frame times.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/hdf5_writer.hpp"
#include "clumpdem/world.hpp"

// Interposes libc's pwrite, with which HDF5's sec2 driver writes the file: when
// g_kill_after_writes reaches zero the process kills itself, right after that write (see
// KillAfterEveryWriteOfAFrame). Inert while it is negative (every other test).
namespace {
volatile long g_kill_after_writes = -1;
volatile long g_writes = 0;
}  // namespace
extern "C" ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  const ssize_t written = ::syscall(SYS_pwrite64, fd, buf, count, offset);
  ++g_writes;
  if (g_kill_after_writes > 0 && --g_kill_after_writes == 0) ::raise(SIGKILL);
  return written;
}

namespace {

using namespace clumpdem;
namespace fs = std::filesystem;

// --- a writer that keeps the frames it is given, for comparison ------------------------------
struct Snapshot {
  double time;
  long step;
  std::vector<Vec3> position, velocity, angular_velocity;
  std::vector<Quat> orientation;
};

class Recorder : public Writer {
 public:
  void begin(const WorldModel&, const WorldState&) override { ++begun; }
  void write_frame(const WorldModel& m, const WorldState& s) override {
    frames.push_back({s.time, s.steps, s.position, s.velocity, s.angular_velocity(m), s.orientation});
  }
  void end(const WorldModel&, const WorldState&) override { ++ended; }
  std::vector<Snapshot> frames;
  int begun = 0, ended = 0;
};

// --- a scratch directory per test ------------------------------------------------------------
class Hdf5WriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "clumpdem_hdf5_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    for (const auto& e : fs::directory_iterator(dir_, ec)) fs::permissions(e.path(), fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// --- the scene: two materials, a box, single spheres and a two-sphere clump --------------------
struct Scene {
  Material glass = Material::make(1e7, 0.3, 2500.0, "glass");
  Material steel = Material::make(2e8, 0.25, 7800.0, "steel");
  TemplatePtr ball = Template::sphere(0.01, glass);
  TemplatePtr dimer;
  std::unique_ptr<World> world = std::make_unique<World>(Vec3(0.0, 0.0, -9.81));

  explicit Scene(bool walls = true) {
    // A dimer given in a frame rotated 30 degrees about z from its principal axes.
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    Mat3 r;
    r << c, -s, 0, s, c, 0, 0, 0, 1;
    MassProperties mp;
    mp.mass = 2e-2;
    mp.center_of_mass = Vec3(0.001, 0.002, 0.003);
    mp.inertia = r * Vec3(1.0e-6, 2.0e-6, 2.5e-6).asDiagonal() * r.transpose();
    const Vec3 axis = r.col(0) * 0.006;
    dimer = Template::from_spheres({mp.center_of_mass - axis, mp.center_of_mass + axis}, {0.008, 0.008}, glass, mp);

    World& w = *world;
    w.set_interaction(glass, glass, Interaction::from_restitution(0.5, 0.3));
    w.set_interaction(glass, steel, Interaction::from_restitution(0.8, 0.2, 0.1, true));
    if (walls) w.add_box(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), steel);
    w.add_body(ball, Vec3(0.03, 0.03, 0.02), quat_identity(), Vec3(0.1, 0.0, -0.2), Vec3(0.0, 3.0, 0.0));
    w.add_body(ball, Vec3(0.05, 0.03, 0.02), quat_identity(), Vec3(-0.1, 0.0, 0.0));
    w.add_body(dimer, Vec3(0.05, 0.06, 0.05), Quat(0.9, 0.1, 0.3, -0.2), Vec3(0.0, 0.05, 0.0), Vec3(1.0, -2.0, 0.5));
    w.add_body(ball, Vec3(0.07, 0.07, 0.012), quat_identity(), Vec3(0.0, 0.0, -0.5));
    w.set_dt(1e-5);
  }
};

// --- reading back with the HDF5 C API --------------------------------------------------------
struct Array {
  std::vector<hsize_t> dims;
  std::vector<double> values;
};

std::vector<hsize_t> dims_of(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

Array read_doubles(hid_t file, const char* name) {
  Array a;
  const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  if (d < 0) return a;
  const hid_t t = H5Dget_type(d);
  EXPECT_EQ(H5Tget_class(t), H5T_FLOAT) << name;
  EXPECT_EQ(H5Tget_size(t), 8u) << name;
  H5Tclose(t);
  const hid_t s = H5Dget_space(d);
  a.dims = dims_of(s);
  a.values.resize(H5Sget_simple_extent_npoints(s));
  if (!a.values.empty()) {
    EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.values.data()), 0);
  }
  H5Sclose(s);
  H5Dclose(d);
  return a;
}

std::vector<long long> read_ints(hid_t file, const char* name, std::vector<hsize_t>* dims, size_t bytes) {
  std::vector<long long> out;
  const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  if (d < 0) return out;
  const hid_t t = H5Dget_type(d);
  EXPECT_EQ(H5Tget_class(t), H5T_INTEGER) << name;
  EXPECT_EQ(H5Tget_size(t), bytes) << name;
  H5Tclose(t);
  const hid_t s = H5Dget_space(d);
  *dims = dims_of(s);
  out.resize(H5Sget_simple_extent_npoints(s));
  if (!out.empty()) {
    EXPECT_GE(H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0);
  }
  H5Sclose(s);
  H5Dclose(d);
  return out;
}

hid_t open_attr(hid_t file, const std::string& object, const char* name) {
  const hid_t a = H5Aopen_by_name(file, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << " @" << name;
  return a;
}

std::vector<double> attr_doubles(hid_t file, const std::string& object, const char* name,
                                 std::vector<hsize_t>* dims = nullptr) {
  std::vector<double> out;
  const hid_t a = open_attr(file, object, name);
  if (a < 0) return out;
  const hid_t s = H5Aget_space(a);
  if (dims) *dims = dims_of(s);
  out.resize(H5Sget_simple_extent_npoints(s));
  EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, out.data()), 0);
  H5Sclose(s);
  H5Aclose(a);
  return out;
}

double attr_double(hid_t file, const std::string& object, const char* name) {
  std::vector<hsize_t> dims;
  const auto v = attr_doubles(file, object, name, &dims);
  EXPECT_TRUE(dims.empty()) << name << " should be a scalar";
  return v.empty() ? NAN : v[0];
}

long long attr_int(hid_t file, const std::string& object, const char* name) {
  long long v = -12345;
  const hid_t a = open_attr(file, object, name);
  if (a < 0) return v;
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_INTEGER) << name;
  H5Tclose(t);
  EXPECT_GE(H5Aread(a, H5T_NATIVE_LLONG, &v), 0);
  H5Aclose(a);
  return v;
}

std::string attr_string(hid_t file, const std::string& object, const char* name) {
  std::string out;
  const hid_t a = open_attr(file, object, name);
  if (a < 0) return out;
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_STRING);
  EXPECT_TRUE(H5Tis_variable_str(t) > 0);
  char* text = nullptr;
  EXPECT_GE(H5Aread(a, t, &text), 0);
  if (text) {
    out = text;
    H5free_memory(text);
  }
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

// Frames in the file equal the recorded snapshots, bit for bit.
void expect_frames(hid_t f, const std::vector<Snapshot>& frames, hsize_t n) {
  const hsize_t t = frames.size();
  const Array time = read_doubles(f, "/time");
  ASSERT_EQ(time.dims, (std::vector<hsize_t>{t}));
  std::vector<hsize_t> sdims;
  const auto steps = read_ints(f, "/step", &sdims, 8);
  ASSERT_EQ(sdims, (std::vector<hsize_t>{t}));
  const Array x = read_doubles(f, "/body/position");
  const Array q = read_doubles(f, "/body/orientation");
  const Array v = read_doubles(f, "/body/velocity");
  const Array w = read_doubles(f, "/body/angular_velocity");
  ASSERT_EQ(x.dims, (std::vector<hsize_t>{t, n, 3}));
  ASSERT_EQ(q.dims, (std::vector<hsize_t>{t, n, 4}));
  ASSERT_EQ(v.dims, (std::vector<hsize_t>{t, n, 3}));
  ASSERT_EQ(w.dims, (std::vector<hsize_t>{t, n, 3}));
  for (hsize_t k = 0; k < t; ++k) {
    const Snapshot& s = frames[k];
    EXPECT_EQ(time.values[k], s.time) << "frame " << k;
    EXPECT_EQ(steps[k], s.step) << "frame " << k;
    for (hsize_t b = 0; b < n; ++b) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(x.values[(k * n + b) * 3 + c], s.position[b][c]) << "frame " << k << " body " << b;
        EXPECT_EQ(v.values[(k * n + b) * 3 + c], s.velocity[b][c]) << "frame " << k << " body " << b;
        EXPECT_EQ(w.values[(k * n + b) * 3 + c], s.angular_velocity[b][c]) << "frame " << k << " body " << b;
      }
      for (int c = 0; c < 4; ++c)
        EXPECT_EQ(q.values[(k * n + b) * 4 + c], s.orientation[b][c]) << "frame " << k << " body " << b;
    }
  }
}

// Runs the scene with an Hdf5Writer and a Recorder side by side.
std::vector<Snapshot> run_scene(Scene& scene, const std::shared_ptr<Writer>& h5, long steps, double every) {
  auto rec = std::make_shared<Recorder>();
  scene.world->add_writer(h5, every);
  scene.world->add_writer(rec, every);
  scene.world->step(steps);
  return rec->frames;
}

// --------------------------------------------------------------------------------------------

TEST_F(Hdf5WriterTest, WritesSceneAndFramesExactly) {
  Scene scene;
  World& w = *scene.world;
  const std::string path = file("run.h5");
  auto h5 = std::make_shared<Hdf5Writer>(path);
  EXPECT_EQ(h5->path(), path);
  const auto frames = run_scene(scene, h5, 2000, 2e-3);  // 0.02 s
  ASSERT_GE(frames.size(), 5u);
  w.close_writers();

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);  // a closed file: no flags
  ASSERT_GE(f, 0);
  const hsize_t n = w.n_bodies();
  expect_frames(f, frames, n);

  // The 1.10 file format (superblock version 3, for SWMR writing); the frame datasets' chunks are
  // indexed by extensible arrays (append-only, no B-tree node splits).
  H5F_info2_t info;
  ASSERT_GE(H5Fget_info2(f, &info), 0);
  EXPECT_EQ(info.super.version, 3u);
  for (const char* name :
       {"/time", "/step", "/body/position", "/body/orientation", "/body/velocity", "/body/angular_velocity"}) {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    H5D_chunk_index_t index;
    ASSERT_GE(H5Dget_chunk_index_type(d, &index), 0) << name;
    EXPECT_EQ(index, H5D_CHUNK_IDX_EARRAY) << name;
    H5Dclose(d);
  }

  // Root attributes.
  EXPECT_EQ(attr_string(f, "/", "format"), "clumpdem-trajectory");
  EXPECT_EQ(attr_int(f, "/", "format_version"), 2);
  EXPECT_EQ(attr_string(f, "/", "units"), "SI (m, kg, s, N, rad)");
  EXPECT_EQ(attr_string(f, "/", "orientation_convention"), "(w, x, y, z), body (principal) frame to world");
  EXPECT_EQ(attr_double(f, "/", "time_step"), w.dt());
  EXPECT_EQ(attr_doubles(f, "/", "gravity"), (std::vector<double>{0.0, 0.0, -9.81}));
  EXPECT_EQ(attr_double(f, "/", "skin"), 0.2 * 0.008);  // default: 0.2 x the smallest member radius

  // Body templates.
  std::vector<hsize_t> dims;
  const auto tmpl = read_ints(f, "/body/template", &dims, 4);
  ASSERT_EQ(dims, (std::vector<hsize_t>{n}));
  for (hsize_t b = 0; b < n; ++b) EXPECT_EQ(tmpl[b], w.body_template()[b]);

  // Templates.
  ASSERT_EQ(w.templates().size(), 2u);
  for (std::size_t k = 0; k < w.templates().size(); ++k) {
    const Template& t = *w.templates()[k];
    const std::string g = "/template/" + std::to_string(k);
    const Array centers = read_doubles(f, (g + "/sphere_centers").c_str());
    const Array radii = read_doubles(f, (g + "/sphere_radii").c_str());
    const hsize_t ns = t.n_spheres();
    ASSERT_EQ(centers.dims, (std::vector<hsize_t>{ns, 3}));
    ASSERT_EQ(radii.dims, (std::vector<hsize_t>{ns}));
    for (hsize_t i = 0; i < ns; ++i) {
      EXPECT_EQ(radii.values[i], t.sphere_radii()[i]);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(centers.values[i * 3 + c], t.sphere_centers()[i][c]);
    }
    EXPECT_EQ(attr_double(f, g, "mass"), t.mass());
    EXPECT_EQ(attr_doubles(f, g, "principal_inertia"),
              (std::vector<double>{t.principal_inertia()[0], t.principal_inertia()[1], t.principal_inertia()[2]}));
    const auto rot = attr_doubles(f, g, "input_rotation", &dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{3, 3}));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_EQ(rot[3 * i + j], t.input_rotation()(i, j)) << i << "," << j;
    const Vec3& com = t.input_center_of_mass();
    EXPECT_EQ(attr_doubles(f, g, "input_center_of_mass"), (std::vector<double>{com[0], com[1], com[2]}));
    EXPECT_EQ(attr_int(f, g, "material"), 0);  // glass is the first material the world met
    EXPECT_EQ(attr_int(f, g, "n_spheres"), t.n_spheres());
  }
  // The dimer's input frame is rotated: the row-major layout is checked on a non-symmetric matrix.
  EXPECT_NE(w.templates()[1]->input_rotation()(0, 1), w.templates()[1]->input_rotation()(1, 0));

  // Materials.
  ASSERT_EQ(w.materials().size(), 2u);
  for (std::size_t k = 0; k < w.materials().size(); ++k) {
    const Material& m = w.materials()[k];
    const std::string g = "/material/" + std::to_string(k);
    EXPECT_EQ(attr_double(f, g, "young_modulus"), m.young_modulus);
    EXPECT_EQ(attr_double(f, g, "poisson_ratio"), m.poisson_ratio);
    EXPECT_EQ(attr_double(f, g, "density"), m.density);
    EXPECT_EQ(attr_string(f, g, "name"), m.name);
  }

  // Walls.
  const hsize_t nw = w.walls().size();
  ASSERT_EQ(nw, 6u);
  const Array wp = read_doubles(f, "/wall/point");
  const Array wn = read_doubles(f, "/wall/normal");
  const auto wm = read_ints(f, "/wall/material", &dims, 4);
  ASSERT_EQ(wp.dims, (std::vector<hsize_t>{nw, 3}));
  ASSERT_EQ(wn.dims, (std::vector<hsize_t>{nw, 3}));
  ASSERT_EQ(dims, (std::vector<hsize_t>{nw}));
  for (hsize_t i = 0; i < nw; ++i) {
    EXPECT_EQ(wm[i], w.walls()[i].material);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(wp.values[i * 3 + c], w.walls()[i].point[c]);
      EXPECT_EQ(wn.values[i * 3 + c], w.walls()[i].normal[c]);
    }
  }

  // Interactions.
  ASSERT_EQ(w.interactions().size(), 2u);
  for (const auto& [pair, inter] : w.interactions()) {
    const std::string g = "/interaction/" + std::to_string(pair.first) + "_" + std::to_string(pair.second);
    EXPECT_EQ(attr_int(f, g, "material_a"), pair.first);
    EXPECT_EQ(attr_int(f, g, "material_b"), pair.second);
    EXPECT_EQ(attr_double(f, g, "damping_ratio"), inter.damping_ratio);
    EXPECT_EQ(attr_double(f, g, "tangential_damping_ratio"), inter.tangential_damping_ratio);
    EXPECT_EQ(attr_double(f, g, "friction"), inter.friction);
    EXPECT_EQ(attr_int(f, g, "clamp_normal_force"), inter.clamp_normal_force ? 1 : 0);
    EXPECT_EQ(attr_double(f, g, "restitution"), inter.restitution);
  }
  EXPECT_EQ(attr_double(f, "/interaction/0_1", "restitution"), 0.8);
  EXPECT_EQ(attr_int(f, "/interaction/0_1", "clamp_normal_force"), 1);
  EXPECT_EQ(attr_double(f, "/interaction/0_1", "tangential_damping_ratio"), 0.1);

  EXPECT_GE(H5Fclose(f), 0);
}

TEST_F(Hdf5WriterTest, ZeroWallsGiveZeroLengthDatasets) {
  Scene scene(/*walls=*/false);
  const std::string path = file("nowalls.h5");
  auto h5 = std::make_shared<Hdf5Writer>(path);
  const auto frames = run_scene(scene, h5, 30, 1e-4);
  scene.world->close_writers();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  expect_frames(f, frames, scene.world->n_bodies());
  EXPECT_EQ(read_doubles(f, "/wall/point").dims, (std::vector<hsize_t>{0, 3}));
  EXPECT_EQ(read_doubles(f, "/wall/normal").dims, (std::vector<hsize_t>{0, 3}));
  std::vector<hsize_t> dims;
  read_ints(f, "/wall/material", &dims, 4);
  EXPECT_EQ(dims, (std::vector<hsize_t>{0}));
  H5Fclose(f);
}

TEST_F(Hdf5WriterTest, SkinAndTimeStepAsSet) {
  Scene scene;
  scene.world->skin = 0.003;
  scene.world->set_dt(2e-5);
  const std::string path = file("skin.h5");
  auto h5 = std::make_shared<Hdf5Writer>(path);
  run_scene(scene, h5, 10, 1e-4);
  scene.world->close_writers();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(attr_double(f, "/", "skin"), 0.003);
  EXPECT_EQ(attr_double(f, "/", "time_step"), 2e-5);
  H5Fclose(f);
}

TEST_F(Hdf5WriterTest, SameRunGivesSameBytes) {
  // No timestamps and no uninitialised bytes in the file: a repeated run is byte-identical.
  std::vector<std::string> contents;
  for (int k = 0; k < 2; ++k) {
    Scene scene;
    const std::string path = file("same" + std::to_string(k) + ".h5");
    run_scene(scene, std::make_shared<Hdf5Writer>(path), 500, 1e-4);
    scene.world->close_writers();
    std::ifstream in(path, std::ios::binary);
    contents.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (k == 0) ::sleep(1);  // so that a timestamp, if one were written, would differ
  }
  ASSERT_GT(contents[0].size(), 0u);
  EXPECT_TRUE(contents[0] == contents[1]) << "the two files differ";
}

TEST_F(Hdf5WriterTest, BadPathIsInvalidArgument) {
  auto expect_invalid = [](const std::string& path, const std::string& reason) {
    try {
      Hdf5Writer w(path);
      ADD_FAILURE() << "no exception for " << path;
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(reason), std::string::npos) << msg;
    }
  };
  expect_invalid(file("missing/dir/run.h5"), "does not exist");
  expect_invalid(dir_.string(), "is a directory");
  {
    std::FILE* plain = std::fopen(file("plain.txt").c_str(), "w");
    ASSERT_NE(plain, nullptr);
    std::fclose(plain);
  }
  expect_invalid(file("plain.txt/run.h5"), "not a directory");
  expect_invalid("", "empty");
}

TEST_F(Hdf5WriterTest, NoPermissionIsInvalidArgument) {
  const fs::path locked = dir_ / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  if (::access(locked.c_str(), W_OK) == 0) GTEST_SKIP() << "running with privileges that ignore permissions";
  const std::string path = (locked / "run.h5").string();
  try {
    Hdf5Writer w(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("no permission"), std::string::npos) << msg;
  }
}

TEST_F(Hdf5WriterTest, ConstructorCreatesTheFile) {
  const std::string path = file("early.h5");
  {
    std::FILE* old = std::fopen(path.c_str(), "w");
    ASSERT_NE(old, nullptr);
    std::fputs("not an HDF5 file", old);
    std::fclose(old);
  }
  try {
    Hdf5Writer w(path);  // an existing file is refused by default
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("already exists"), std::string::npos) << msg;
    EXPECT_NE(msg.find("overwrite"), std::string::npos) << msg;
  }
  EXPECT_LE(H5Fis_hdf5(path.c_str()), 0);  // untouched
  {
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "not an HDF5 file");
  }
  Hdf5Writer w(path, /*overwrite=*/true);  // truncates
  EXPECT_GT(H5Fis_hdf5(path.c_str()), 0);
}

TEST_F(Hdf5WriterTest, NulInPathIsInvalidArgument) {
  const std::string path = file("a") + std::string(1, '\0') + "b.h5";
  try {
    Hdf5Writer w(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("NUL"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file("a")));  // nothing created under the cut name
}

TEST_F(Hdf5WriterTest, FlushIsCallableAtAnyTime) {
  Scene scene;
  const std::string path = file("flush.h5");
  Hdf5Writer w(path);
  w.flush(scene.world->model(), scene.world->state());  // before begin: nothing to write yet
  w.begin(scene.world->model(), scene.world->state());
  w.write_frame(scene.world->model(), scene.world->state());
  w.flush(scene.world->model(), scene.world->state());
  w.end(scene.world->model(), scene.world->state());
  w.flush(scene.world->model(), scene.world->state());  // after end: no-op
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_doubles(f, "/time").dims, (std::vector<hsize_t>{1}));
  H5Fclose(f);
}

TEST_F(Hdf5WriterTest, ChangedBodyCountThrows) {
  Scene a, b;
  b.world->add_body(b.ball, Vec3(0.08, 0.02, 0.08));
  Hdf5Writer w(file("count.h5"));
  EXPECT_THROW(w.write_frame(a.world->model(), a.world->state()), std::runtime_error);  // before begin
  w.begin(a.world->model(), a.world->state());
  EXPECT_THROW(w.begin(a.world->model(), a.world->state()), std::runtime_error);
  w.write_frame(a.world->model(), a.world->state());
  try {
    w.write_frame(b.world->model(), b.world->state());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("number of bodies"), std::string::npos) << e.what();
  }
  w.write_frame(a.world->model(), a.world->state());  // the failed frame left nothing behind
  w.end(a.world->model(), a.world->state());
  EXPECT_THROW(w.write_frame(a.world->model(), a.world->state()), std::runtime_error);  // after end

  const hid_t f = H5Fopen(file("count.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_doubles(f, "/time").dims, (std::vector<hsize_t>{2}));
  EXPECT_EQ(read_doubles(f, "/body/position").dims, (std::vector<hsize_t>{2, 4, 3}));
  H5Fclose(f);
}

TEST_F(Hdf5WriterTest, DestructorClosesTheFile) {
  Scene scene;
  const std::string path = file("dtor.h5");
  std::vector<Snapshot> frames;
  {
    auto h5 = std::make_shared<Hdf5Writer>(path);
    Recorder rec;
    h5->begin(scene.world->model(), scene.world->state());
    for (int k = 0; k < 3; ++k) {
      h5->write_frame(scene.world->model(), scene.world->state());
      rec.write_frame(scene.world->model(), scene.world->state());
      scene.world->step(5);
    }
    frames = rec.frames;
  }  // no end()
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  expect_frames(f, frames, scene.world->n_bodies());
  H5Fclose(f);
}

// A file whose writer died (crash, kill) keeps its superblock's "open for SWMR writing" flags:
// a plain read-only open is refused (HDF5: "file is already open for write"); an open for SWMR
// reading works (docs/file-format.md).
hid_t open_killed(const std::string& path) {
  return H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
}

// A run that stops without closing the file (crash, kill): the file is refused by a plain
// read-only open, opens for SWMR reading and holds every frame written before the stop.
enum class Stop { exit, kill, abort };

void early_stop(const std::string& path, Stop how) {
  constexpr long kSteps = 300;
  constexpr double kEvery = 2e-4;  // 20 steps per frame
  // The reference: the same (deterministic) run in this process, recorded in memory.
  std::vector<Snapshot> frames;
  {
    Scene scene;
    auto rec = std::make_shared<Recorder>();
    scene.world->add_writer(rec, kEvery);
    scene.world->step(kSteps);
    frames = rec->frames;
  }
  ASSERT_GE(frames.size(), 10u);

  std::fflush(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Child: write, then stop without ending the writer or running any destructor.
    Scene* scene = new Scene;
    auto* h5 = new std::shared_ptr<Hdf5Writer>(std::make_shared<Hdf5Writer>(path));
    scene->world->add_writer(*h5, kEvery);
    scene->world->step(kSteps);
    if (how == Stop::kill) ::raise(SIGKILL);
    if (how == Stop::abort) {
      const rlimit no_core{0, 0};
      ::setrlimit(RLIMIT_CORE, &no_core);
      std::signal(SIGABRT, SIG_DFL);
      std::abort();
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  if (how == Stop::exit) {
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  } else {
    ASSERT_TRUE(WIFSIGNALED(status)) << status;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t plain = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_LT(plain, 0) << "a file that was never closed opens without SWMR";
  if (plain >= 0) H5Fclose(plain);
  const hid_t f = open_killed(path);
  ASSERT_GE(f, 0) << "a file that was never closed does not open for SWMR reading";
  expect_frames(f, frames, 4);
  EXPECT_GE(H5Fclose(f), 0);
}

TEST_F(Hdf5WriterTest, EarlyExitLeavesReadableFile) { early_stop(file("exit.h5"), Stop::exit); }
TEST_F(Hdf5WriterTest, KillLeavesReadableFile) { early_stop(file("kill.h5"), Stop::kill); }
TEST_F(Hdf5WriterTest, AbortLeavesReadableFile) { early_stop(file("abort.h5"), Stop::abort); }

// The checks of SigkillAtRandomMomentsLeavesCompleteFrames on one killed file; `frames` = T.
void check_killed_file(const std::string& path, int run, int kBodies, hsize_t& frames) {
  const hid_t f = open_killed(path);
  ASSERT_GE(f, 0) << "run " << run << ": the killed file does not open";
  const Array time = read_doubles(f, "/time");
  ASSERT_EQ(time.dims.size(), 1u);
  frames = time.dims[0];
  ASSERT_GE(frames, 1u) << "run " << run;
  // /step: 0, 1, 2, ... (a frame every step); /time increasing.
  {
    const hid_t d = H5Dopen2(f, "/step", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    const hid_t space = H5Dget_space(d);
    const std::vector<hsize_t> dims = dims_of(space);
    H5Sclose(space);
    ASSERT_EQ(dims.size(), 1u);
    ASSERT_GE(dims[0], frames) << "run " << run;
    std::vector<std::int64_t> steps(dims[0]);
    ASSERT_GE(H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps.data()), 0) << "run " << run;
    for (hsize_t k = 0; k < frames; ++k) ASSERT_EQ(steps[k], static_cast<std::int64_t>(k)) << "run " << run;
    H5Dclose(d);
    for (hsize_t k = 1; k < frames; ++k) ASSERT_GT(time.values[k], time.values[k - 1]) << "run " << run;
  }
  // The first T frames of every body series, read as a hyperslab (the series may be longer).
  for (const auto& [name, columns] : {std::pair<const char*, hsize_t>{"/body/position", 3},
                                      {"/body/orientation", 4},
                                      {"/body/velocity", 3},
                                      {"/body/angular_velocity", 3}}) {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    const hid_t space = H5Dget_space(d);
    const std::vector<hsize_t> dims = dims_of(space);
    ASSERT_EQ(dims.size(), 3u) << name;
    ASSERT_GE(dims[0], frames) << "run " << run << " " << name << ": shorter than /time";
    ASSERT_EQ(dims[1], static_cast<hsize_t>(kBodies)) << name;
    ASSERT_EQ(dims[2], columns) << name;
    const hsize_t start[3] = {0, 0, 0}, count[3] = {frames, dims[1], columns};
    ASSERT_GE(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), 0);
    const hid_t mem = H5Screate_simple(3, count, nullptr);
    std::vector<double> v(frames * dims[1] * columns);
    ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, v.data()), 0)
        << "run " << run << " " << name << ": the first " << frames << " frames do not read";
    for (double x : v) ASSERT_TRUE(std::isfinite(x)) << "run " << run << " " << name;
    if (columns == 4) {
      for (std::size_t q = 0; q < v.size(); q += 4) {
        const double norm2 = v[q] * v[q] + v[q + 1] * v[q + 1] + v[q + 2] * v[q + 2] + v[q + 3] * v[q + 3];
        ASSERT_NEAR(norm2, 1.0, 1e-9) << "run " << run << ": frame " << q / 4 / kBodies << " is not complete";
      }
    }
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
}

// A lattice of n balls 1 cm apart, falling without contacts.
std::unique_ptr<World> lattice(int n, const Material& glass, const TemplatePtr& ball) {
  auto world = std::make_unique<World>(Vec3(0.0, 0.0, -9.81));
  world->set_interaction(glass, glass, Interaction::from_restitution(0.5, 0.3));
  for (int i = 0; i < n; ++i)
    world->add_body(ball, Vec3(0.01 * (i % 15), 0.01 * ((i / 15) % 15), 0.1 + 0.01 * (i / 225)), quat_identity(),
                    Vec3(0.01 * (i % 7), 0.0, 0.0));
  world->set_dt(1e-5);
  return world;
}

// Every crash point of a frame, exhaustively: a child records frames 0 .. F-1, then is killed
// right after the k-th write (pwrite) of frame F, for k = 1, 2, ... until frame F completes.
// Each file must hold F or F + 1 complete frames. F = CLUMPDEM_CRASH_FRAME; by default 10; 64
// and 121, where the 1.8 format's v1 B-tree chunk indexes split a node (3,000 bodies, a chunk
// per frame: a kill during that flush left earlier frames unreadable); and 4, 20, 84 and 244,
// where the extensible arrays of the 1.10 format allocate a new data block (24 writes instead
// of 20) or, at 244, a super block (28 writes).
TEST_F(Hdf5WriterTest, KillAfterEveryWriteOfAFrame) {
  constexpr int kBodies = 3000;
  const Material glass = Material::make(1e7, 0.3, 2500.0, "glass");
  const TemplatePtr ball = Template::sphere(0.004, glass);
  const std::unique_ptr<World> world = lattice(kBodies, glass, ball);
  std::vector<int> crash_frames{4, 10, 20, 64, 84, 121, 244};
  if (const char* env = std::getenv("CLUMPDEM_CRASH_FRAME")) crash_frames = {std::max(2, std::atoi(env))};
  for (const int frame : crash_frames) {
    long writes_in_frame = 0;
    for (long k = 1;; ++k) {
      const std::string path = file("crash" + std::to_string(frame) + "_" + std::to_string(k) + ".h5");
      std::fflush(nullptr);
      const pid_t pid = ::fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        world->add_writer(std::make_shared<Hdf5Writer>(path), world->dt());
        world->step(frame - 1);  // frames 0 .. frame - 1 (the first step writes two)
        g_writes = 0;
        g_kill_after_writes = k;
        world->step(1);  // frame `frame`, killed after its k-th write
        g_kill_after_writes = -1;
        ::_exit(g_writes > 0 && g_writes < 250 ? static_cast<int>(g_writes) : 255);  // completed: the count
      }
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      const bool killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
      ASSERT_TRUE(killed || (WIFEXITED(status) && WEXITSTATUS(status) != 255)) << status;
      if (!killed) writes_in_frame = WEXITSTATUS(status);
      hsize_t frames = 0;
      check_killed_file(path, static_cast<int>(k), kBodies, frames);
      if (HasFatalFailure()) {
        ADD_FAILURE() << "frame " << frame << ", killed after write " << k;
        if (const char* keep = std::getenv("CLUMPDEM_KILL_KEEP"))
          fs::copy_file(path, fs::path(keep) / fs::path(path).filename());
        return;
      }
      if (killed) {
        EXPECT_TRUE(frames == static_cast<hsize_t>(frame) || frames == static_cast<hsize_t>(frame) + 1)
            << "killed after write " << k << " of frame " << frame << ": " << frames << " frames";
      } else {
        EXPECT_EQ(frames, static_cast<hsize_t>(frame) + 1);
      }
      fs::remove(path);
      if (!killed) break;
    }
    EXPECT_GT(writes_in_frame, 2) << "frame " << frame;
    std::printf("frame %d: killed after each of its %ld writes\n", frame, writes_in_frame);
  }
}

// Crash consistency under SIGKILL at random moments: a child records 3,000 bodies with a frame
// every step and is killed at a random moment; every frame up to /time's length must be there
// and complete (step numbers in order, positions and velocities finite, unit quaternions: a frame
// whose chunk was never written reads as HDF5's fill value 0). The moment: once the child has
// recorded a random number of frames (0 to kFrames, which crosses the former B-tree split points
// and the extensible arrays' block allocations, see KillAfterEveryWriteOfAFrame), a random
// delay of up to about two frames' time, so that kills land anywhere inside a frame however
// loaded the machine is. CLUMPDEM_KILL_RUNS sets the number of kills (default 40);
// CLUMPDEM_KILL_KEEP=dir keeps a failing file there.
TEST_F(Hdf5WriterTest, SigkillAtRandomMomentsLeavesCompleteFrames) {
  constexpr int kBodies = 3000;
  constexpr int kFrames = 300;
  int runs = 40;
  if (const char* env = std::getenv("CLUMPDEM_KILL_RUNS")) runs = std::max(1, std::atoi(env));
  const Material glass = Material::make(1e7, 0.3, 2500.0, "glass");
  const TemplatePtr ball = Template::sphere(0.004, glass);
  const std::unique_ptr<World> owner = lattice(kBodies, glass, ball);
  World& world = *owner;
  // The child's frame count, shared with the parent.
  void* shared = ::mmap(nullptr, sizeof(long), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(shared, MAP_FAILED);
  volatile long* recorded = static_cast<volatile long*>(shared);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> target_frames(1, kFrames);
  std::uniform_int_distribution<int> delay_us(0, 1000);
  int min_frames = 1 << 30, max_frames = 0;
  for (int run = 0; run < runs; ++run) {
    const std::string path = file("kill" + std::to_string(run) + ".h5");
    const long target = target_frames(rng);
    const int delay = delay_us(rng);
    *recorded = -1;
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      world.add_writer(std::make_shared<Hdf5Writer>(path), world.dt());
      *recorded = 0;
      for (long f = 0; f < kFrames; f += (f == 0 ? 2 : 1)) {
        world.step(1);  // the first step writes frames 0 and 1
        *recorded = f + (f == 0 ? 2 : 1);
      }
      ::pause();  // until killed
      ::_exit(3);
    }
    while (*recorded < target) ::usleep(50);
    ::usleep(static_cast<useconds_t>(delay));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;

    hsize_t frames = 0;
    check_killed_file(path, run, kBodies, frames);
    if (HasFatalFailure()) {
      ADD_FAILURE() << "run " << run << ": killed " << delay << " us after frame " << target;
      if (const char* keep = std::getenv("CLUMPDEM_KILL_KEEP"))
        fs::copy_file(path, fs::path(keep) / fs::path(path).filename());
      break;
    }
    EXPECT_GE(frames, static_cast<hsize_t>(target)) << "run " << run;
    min_frames = std::min<int>(min_frames, static_cast<int>(frames));
    max_frames = std::max<int>(max_frames, static_cast<int>(frames));
    fs::remove(path);
  }
  ::munmap(shared, sizeof(long));
  EXPECT_GT(max_frames, 244) << "the kills did not cross the later block allocations";
  std::printf("%d kills; frames per killed file: %d to %d\n", runs, min_frames, max_frames);
}

}  // namespace
