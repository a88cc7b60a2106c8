// HDF5 trajectory writer (HDF5 C API). The layout is described in docs/file-format.md.
#include "clumpdem/hdf5_writer.hpp"

#include "clumpdem/contact_models.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clumpdem/world_data.hpp"
#include "h5util.hpp"

namespace clumpdem {

namespace {

using h5::Handle;
using h5::take_error_stack;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(Quat) == 4 * sizeof(double), "Quat must be four packed doubles");

constexpr int kFormatVersion = 2;  // 2: the per-wall groups /wall/<k>/
// Chunking of the per-frame datasets: a chunk holds whole frames (several when a frame is
// small, so a chunk is about kTargetChunkBytes), and a frame larger than kMaxChunkBytes is split
// along the body axis. No compression: writing speed first, and the float64 state of a DEM run
// compresses poorly anyway.
constexpr hsize_t kTargetChunkBytes = hsize_t(64) << 10;  // 64 KiB
constexpr hsize_t kMaxChunkBytes = hsize_t(1) << 20;      // 1 MiB
constexpr hsize_t kMaxFramesPerChunk = 8192;

}  // namespace

struct Hdf5Writer::Impl : h5::Ops {
  enum class State { created, begun, ended };

  // One extendible (T, N, columns) float64 dataset.
  struct Series {
    Handle dataset;
    hsize_t columns = 0;
  };

  std::string path;
  State state = State::created;
  Handle file;
  Handle time;  // (T) float64
  Handle step;  // (T) int64
  Series position, orientation, velocity, angular_velocity;
  // Per wall id, (T, c) series: a plane's point and normal or a mesh's frame position and
  // orientation, and the contact force and torque (about the origin) on it.
  struct WallSeries {
    bool mesh = false;
    Handle pose_a, pose_b, force, torque;
  };
  std::vector<WallSeries> wall_series;
  hsize_t n_bodies = 0;
  hsize_t n_frames = 0;

  // An empty dataset of shape (0, inner...) extendible along the first axis, chunked.
  Handle extendible(hid_t parent, const std::string& name, hid_t file_type, std::vector<hsize_t> inner,
                    hsize_t element_bytes) const {
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk;
    for (hsize_t d : inner) {
      dims.push_back(d);
      maxdims.push_back(d);
    }
    // Chunk: whole rows of the innermost axis; the body axis split only for frames > 1 MiB;
    // as many frames as make about 64 KiB (see kTargetChunkBytes).
    hsize_t row_bytes = element_bytes;
    for (std::size_t i = 1; i < inner.size(); ++i) row_bytes *= inner[i];
    hsize_t frame_bytes = row_bytes;
    std::vector<hsize_t> chunk_inner = inner;
    if (!inner.empty()) {
      // Split the rows into equal pieces of at most kMaxChunkBytes (no mostly empty edge chunk).
      const hsize_t rows = std::max<hsize_t>(inner[0], 1);
      const hsize_t max_rows = std::max<hsize_t>(1, kMaxChunkBytes / row_bytes);
      const hsize_t pieces = (rows + max_rows - 1) / max_rows;
      chunk_inner[0] = (rows + pieces - 1) / pieces;
      frame_bytes = chunk_inner[0] * row_bytes;
    }
    const hsize_t frames = std::clamp<hsize_t>(kTargetChunkBytes / frame_bytes, 1, kMaxFramesPerChunk);
    chunk.push_back(frames);
    chunk.insert(chunk.end(), chunk_inner.begin(), chunk_inner.end());
    // A zero-length axis (no bodies) cannot bound a chunk of length 1: let it grow instead.
    for (std::size_t i = 1; i < maxdims.size(); ++i)
      if (maxdims[i] == 0) maxdims[i] = H5S_UNLIMITED;

    Handle space = simple_space(dims, maxdims.data());
    Handle dcpl = untimed(H5P_DATASET_CREATE);
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
          "setting the chunking of '" + name + "'");
    return Handle(
        check_id(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 "creating dataset '" + name + "'"),
        H5Dclose);
  }
  // Grows `dset` to frame + 1 frames and writes `data` (one frame, packed) at `frame`.
  void append(hid_t dset, const std::vector<hsize_t>& inner, hid_t mem_type, const void* data,
              const std::string& name) const {
    std::vector<hsize_t> dims{n_frames + 1}, start{n_frames}, count{1};
    hsize_t size = 1;
    for (hsize_t d : inner) {
      dims.push_back(d);
      start.push_back(0);
      count.push_back(d);
      size *= d;
    }
    check(H5Dset_extent(dset, dims.data()), "extending '" + name + "'");
    if (size == 0) return;
    Handle file_space(check_id(H5Dget_space(dset), "getting the dataspace of '" + name + "'"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          "selecting a frame of '" + name + "'");
    Handle mem_space = simple_space(count);
    check(H5Dwrite(dset, mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
          "writing a frame of '" + name + "'");
  }
  void append_series(const Series& s, const double* data, const std::string& name) const {
    append(s.dataset.get(), {n_bodies, s.columns}, H5T_NATIVE_DOUBLE, data, name);
  }
  // The walls' series of one frame (poses as placed at the frame's time, loads of the last
  // evaluation), each dataset flushed.
  void append_walls(const WorldModel& model, const WorldState& state) {
    if (wall_series.empty()) return;
    std::vector<Vec3> force, torque;
    wall_loads(model, state, force, torque);
    for (std::size_t id = 0; id < wall_series.size(); ++id) {
      const WallSeries& w = wall_series[id];
      const std::string name = "/wall/" + std::to_string(id) + "/";
      const int i = model.wall_index[id];
      if (w.mesh) {
        append(w.pose_a.get(), {3}, H5T_NATIVE_DOUBLE, model.meshes[i].position.data(), name + "position");
        append(w.pose_b.get(), {4}, H5T_NATIVE_DOUBLE, model.meshes[i].orientation.data(), name + "orientation");
      } else {
        append(w.pose_a.get(), {3}, H5T_NATIVE_DOUBLE, model.walls[i].point.data(), name + "point");
        append(w.pose_b.get(), {3}, H5T_NATIVE_DOUBLE, model.walls[i].normal.data(), name + "normal");
      }
      append(w.force.get(), {3}, H5T_NATIVE_DOUBLE, force[id].data(), name + "force");
      append(w.torque.get(), {3}, H5T_NATIVE_DOUBLE, torque[id].data(), name + "torque");
      for (const Handle* d : {&w.pose_a, &w.pose_b, &w.force, &w.torque})
        check(H5Dflush(d->get()), "flushing the frame's wall data");
    }
  }

  // Closes every object and the file; returns false if closing the file failed.
  bool close_all() {
    bool ok = true;
    for (Handle* h :
         {&time, &step, &position.dataset, &orientation.dataset, &velocity.dataset, &angular_velocity.dataset})
      if (h->reset() < 0) ok = false;
    for (WallSeries& w : wall_series)
      for (Handle* h : {&w.pose_a, &w.pose_b, &w.force, &w.torque})
        if (h->reset() < 0) ok = false;
    if (file.reset() < 0) ok = false;
    state = State::ended;
    return ok;
  }

  void write_scene(const WorldModel& model);
};

void Hdf5Writer::Impl::write_scene(const WorldModel& model) {
  const hid_t root = file.get();
  const auto& materials = model.materials;

  // Root attributes.
  attr_string(root, "format", "clumpdem-trajectory");
  attr_int(root, "format_version", kFormatVersion);
  attr_string(root, "units", "SI (m, kg, s, N, rad)");
  attr_string(root, "orientation_convention", "(w, x, y, z), body (principal) frame to world");
  attr_double(root, "time_step", model.dt);
  const Vec3& g = model.gravity;
  attr_doubles(root, "gravity", {3}, g.data());
  // The skin in effect (world.skin, or the core's default).
  const double skin = model.skin;
  attr_double(root, "skin", skin);

  // Materials.
  {
    Handle grp = group(root, "material");
    for (std::size_t k = 0; k < materials.size(); ++k) {
      const Material& m = materials[k];
      Handle mg = group(grp.get(), std::to_string(k));
      attr_double(mg.get(), "young_modulus", m.young_modulus);
      attr_double(mg.get(), "poisson_ratio", m.poisson_ratio);
      attr_double(mg.get(), "density", m.density);
      attr_string(mg.get(), "name", m.name);
    }
  }

  // Templates.
  {
    Handle grp = group(root, "template");
    const auto& templates = model.templates;
    for (std::size_t k = 0; k < templates.size(); ++k) {
      const Template& t = *templates[k];
      Handle tg = group(grp.get(), std::to_string(k));
      const hsize_t n = static_cast<hsize_t>(t.n_spheres());
      dataset(tg.get(), "sphere_centers", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
              n > 0 ? t.sphere_centers().front().data() : nullptr);
      dataset(tg.get(), "sphere_radii", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n},
              n > 0 ? t.sphere_radii().data() : nullptr);
      attr_double(tg.get(), "mass", t.mass());
      attr_doubles(tg.get(), "principal_inertia", {3}, t.principal_inertia().data());
      double rotation[9];  // row-major: rotation[3 i + j] = R(i, j)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rotation[3 * i + j] = t.input_rotation()(i, j);
      attr_doubles(tg.get(), "input_rotation", {3, 3}, rotation);
      attr_doubles(tg.get(), "input_center_of_mass", {3}, t.input_center_of_mass().data());
      int material = -1;
      for (std::size_t m = 0; m < materials.size(); ++m)
        if (materials[m].id == t.material().id) material = static_cast<int>(m);
      attr_int(tg.get(), "material", material);
      attr_int(tg.get(), "n_spheres", t.n_spheres());
    }
  }

  // Walls: the planes at the start (zero-length datasets when there are none), then a group per
  // wall id.
  {
    Handle grp = group(root, "wall");
    const auto& walls = model.walls;
    const hsize_t w = walls.size();
    std::vector<double> point, normal;
    std::vector<int> material;
    for (const Wall& wall : walls) {
      point.insert(point.end(), wall.point.data(), wall.point.data() + 3);
      normal.insert(normal.end(), wall.normal.data(), wall.normal.data() + 3);
      material.push_back(wall.material);
    }
    dataset(grp.get(), "point", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {w, 3}, point.data());
    dataset(grp.get(), "normal", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {w, 3}, normal.data());
    dataset(grp.get(), "material", H5T_STD_I32LE, H5T_NATIVE_INT, {w}, material.data());
    // Per wall id: what it is, a mesh's triangles once, and the per-frame series.
    wall_series.resize(model.n_walls());
    for (int id = 0; id < model.n_walls(); ++id) {
      Handle wg = group(grp.get(), std::to_string(id));
      WallSeries& ws = wall_series[id];
      ws.mesh = model.wall_is_mesh[id] != 0;
      const int i = model.wall_index[id];
      if (ws.mesh) {
        const MeshWall& m = model.meshes[i];
        attr_string(wg.get(), "kind", "mesh");
        attr_int(wg.get(), "material", m.material);
        attr_int(wg.get(), "one_sided", m.one_sided ? 1 : 0);
        dataset(wg.get(), "vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {m.vertices.size(), 3},
                m.vertices.front().data());
        std::vector<int> tri;
        for (const auto& t : m.triangles) tri.insert(tri.end(), t.begin(), t.end());
        dataset(wg.get(), "triangles", H5T_STD_I32LE, H5T_NATIVE_INT, {m.triangles.size(), 3}, tri.data());
        ws.pose_a = extendible(wg.get(), "position", H5T_IEEE_F64LE, {3}, 8);
        ws.pose_b = extendible(wg.get(), "orientation", H5T_IEEE_F64LE, {4}, 8);
      } else {
        attr_string(wg.get(), "kind", "plane");
        attr_int(wg.get(), "material", model.walls[i].material);
        ws.pose_a = extendible(wg.get(), "point", H5T_IEEE_F64LE, {3}, 8);
        ws.pose_b = extendible(wg.get(), "normal", H5T_IEEE_F64LE, {3}, 8);
      }
      ws.force = extendible(wg.get(), "force", H5T_IEEE_F64LE, {3}, 8);
      ws.torque = extendible(wg.get(), "torque", H5T_IEEE_F64LE, {3}, 8);
    }
  }

  // Interactions, one group per material pair.
  {
    Handle grp = group(root, "interaction");
    for (const auto& [pair, inter] : model.interactions) {
      Handle ig = group(grp.get(), std::to_string(pair.first) + "_" + std::to_string(pair.second));
      attr_int(ig.get(), "material_a", pair.first);
      attr_int(ig.get(), "material_b", pair.second);
      attr_double(ig.get(), "damping_ratio", inter.damping_ratio);
      attr_double(ig.get(), "tangential_damping_ratio", inter.tangential_damping_ratio);
      attr_double(ig.get(), "friction", inter.friction);
      attr_int(ig.get(), "clamp_normal_force", inter.clamp_normal_force ? 1 : 0);
      attr_double(ig.get(), "restitution", inter.restitution);
      // The sub-models and every other parameter of the registration table (contact_models.hpp).
      for (const char* kind : contact_model_kinds())
        attr_string(ig.get(), std::string(kind) + "_model", chosen_sub_model(inter, kind).name);
      for (const ContactParameter& p : contact_parameters()) {
        const std::string name = p.name;
        if (name == "restitution" || name == "damping_ratio" || name == "tangential_damping_ratio" ||
            name == "friction")
          continue;
        attr_double(ig.get(), name, inter.*p.field);
      }
    }
  }

  // Bodies: the fixed template index, and the per-frame series.
  {
    Handle grp = group(root, "body");
    const std::vector<int>& tmpl = model.body_template;
    dataset(grp.get(), "template", H5T_STD_I32LE, H5T_NATIVE_INT, {n_bodies}, tmpl.data());
    position = Series{extendible(grp.get(), "position", H5T_IEEE_F64LE, {n_bodies, 3}, 8), 3};
    orientation = Series{extendible(grp.get(), "orientation", H5T_IEEE_F64LE, {n_bodies, 4}, 8), 4};
    velocity = Series{extendible(grp.get(), "velocity", H5T_IEEE_F64LE, {n_bodies, 3}, 8), 3};
    angular_velocity = Series{extendible(grp.get(), "angular_velocity", H5T_IEEE_F64LE, {n_bodies, 3}, 8), 3};
  }
  step = extendible(root, "step", H5T_STD_I64LE, {}, 8);
  time = extendible(root, "time", H5T_IEEE_F64LE, {}, 8);
}

Hdf5Writer::Hdf5Writer(std::string path, bool overwrite) : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  impl_->context = "Hdf5Writer('" + impl_->path + "')";
  // Create the file now, so that a bad path fails before the run, not at its first frame. The
  // 1.10 file format, which SWMR writing needs (see begin() and write_frame()).
  impl_->file = h5::create_file(impl_->path, "Hdf5Writer", overwrite, H5F_LIBVER_V110, H5F_LIBVER_V110);
}

Hdf5Writer::~Hdf5Writer() {
  if (impl_ && impl_->state != Impl::State::ended) {
    impl_->close_all();
    H5Eclear2(H5E_DEFAULT);
  }
}

const std::string& Hdf5Writer::path() const { return impl_->path; }

void Hdf5Writer::begin(const WorldModel& model, const WorldState& state) {
  Impl& im = *impl_;
  if (im.state == Impl::State::ended)
    throw std::runtime_error("Hdf5Writer('" + im.path + "'): begin() after end(); the file is closed");
  if (im.state == Impl::State::begun)
    throw std::runtime_error("Hdf5Writer('" + im.path + "'): begin() called twice; use one writer per run");
  im.n_bodies = static_cast<hsize_t>(model.n_bodies());
  (void)state;
  im.write_scene(model);
  // Every object and attribute of the file exists now; from here on only the frame datasets
  // grow. SWMR writing (which flushes the file first) orders each later flush so that the file
  // on disk is always consistent: metadata is written only after the metadata and raw data it
  // points to (flush dependencies), and the 1.10 format indexes the chunks of a dataset with one
  // unlimited axis by an extensible array, which only appends (no B-tree node splits).
  im.check(H5Fstart_swmr_write(im.file.get()), "starting SWMR writing");
  im.state = Impl::State::begun;
}

void Hdf5Writer::write_frame(const WorldModel& model, const WorldState& state) {
  Impl& im = *impl_;
  if (im.state != Impl::State::begun)
    throw std::runtime_error("Hdf5Writer('" + im.path + "'): write_frame() " +
                             (im.state == Impl::State::created ? "before begin()" : "after end()"));
  if (static_cast<hsize_t>(model.n_bodies()) != im.n_bodies)
    throw std::runtime_error("Hdf5Writer('" + im.path + "'): the number of bodies changed from " +
                             std::to_string(im.n_bodies) + " at begin() to " + std::to_string(model.n_bodies()) +
                             "; a trajectory file holds a fixed set of bodies");
  // Crash consistency: /time is the commit point. Phase 1 extends and writes the body datasets
  // and /step and flushes each (H5Dflush under SWMR: raw data, then the chunk index, then the
  // object header with the new extent), so that every byte of the frame is handed to the
  // operating system; only then does phase 2 extend /time and flush it. Until phase 2 has
  // written /time's new extent, /time is one frame short, and its new extent never reaches the
  // file before the frame's data. A reader that takes T from /time sees only complete frames.
  const double* none = nullptr;
  auto packed = [&](const auto& v) { return v.empty() ? none : v.front().data(); };
  // With periodic boundaries, the positions in the cell (as World::body_position reports them).
  std::vector<Vec3> cell;
  if (model.periodic.any()) cell_positions(model, state, cell);
  im.append_series(im.position, packed(model.periodic.any() ? cell : state.position), "/body/position");
  im.append_series(im.orientation, packed(state.orientation), "/body/orientation");
  im.append_series(im.velocity, packed(state.velocity), "/body/velocity");
  im.append_series(im.angular_velocity, packed(state.angular_velocity(model)), "/body/angular_velocity");
  const std::int64_t step = state.steps;
  im.append(im.step.get(), {}, H5T_NATIVE_INT64, &step, "/step");
  im.append_walls(model, state);
  for (const Handle* d :
       {&im.position.dataset, &im.orientation.dataset, &im.velocity.dataset, &im.angular_velocity.dataset, &im.step})
    im.check(H5Dflush(d->get()), "flushing the frame's data");
  const double t = state.time;
  im.append(im.time.get(), {}, H5T_NATIVE_DOUBLE, &t, "/time");
  im.check(H5Dflush(im.time.get()), "flushing /time");
  ++im.n_frames;
}

void Hdf5Writer::flush(const WorldModel& /*model*/, const WorldState& /*state*/) {
  Impl& im = *impl_;
  if (im.state == Impl::State::ended || !im.file.valid()) return;
  im.check(H5Fflush(im.file.get(), H5F_SCOPE_LOCAL), "flushing the file");
}

void Hdf5Writer::end(const WorldModel& /*model*/, const WorldState& /*state*/) {
  Impl& im = *impl_;
  if (im.state == Impl::State::ended) return;
  if (!im.close_all()) im.fail("closing the file");
}

}  // namespace clumpdem
