// clumpdem._core: thin pybind11 bindings of the engine. Arrays returned are copies (NumPy
// arrays owned by Python) unless stated otherwise; C++ exceptions keep their message
// (std::invalid_argument -> ValueError, std::runtime_error -> RuntimeError).
//
// This module links the core alone. The Bullet and ODE broadphases and the HDF5 parts live
// in the modules clumpdem._bullet, _ode and _hdf5 (bullet_module.cpp, ...), imported here on
// first use and handing their objects over in capsules (handoff.hpp); so `import clumpdem`
// maps none of those libraries.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <optional>

#include "clumpdem/contact_models.hpp"
#include "clumpdem/error.hpp"
#include "clumpdem/grid_broadphase.hpp"
#include "clumpdem/progress.hpp"
#include "clumpdem/template_builder.hpp"
#include "clumpdem/text.hpp"
#include "clumpdem/union_mass.hpp"
#include "clumpdem/world.hpp"
#include "arrays.hpp"
#include "handoff.hpp"
using clumpdem::py_arrays::to_points;
#include "vector_caster.hpp"
#include "walls.hpp"

namespace py = pybind11;
using namespace clumpdem;

namespace {

// (n x k) float64 copy of a vector of fixed-size Eigen vectors (contiguous k doubles each).
template <typename V>
py::array_t<double> to_array(const std::vector<V>& v) {
  constexpr py::ssize_t k = V::RowsAtCompileTime;
  static_assert(sizeof(V) == k * sizeof(double), "contiguous vectors expected");
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), k});
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(V));
  return out;
}

template <typename T>
py::array_t<T> to_array_1d(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(T));
  return out;
}

// A broadphase of a plugin module (which imports it on the first call).
std::unique_ptr<BroadPhase> plugin_broadphase(const char* module, const std::string& name) {
  return handoff::take<std::unique_ptr<BroadPhase>>(handoff::plugin(module).attr("make_broadphase")(name),
                                                    handoff::broadphase);
}

std::unique_ptr<BroadPhase> make_broadphase(const std::string& name) {
  if (name == "bullet" || name == "bullet_dbvt" || name == "bullet_sap") return plugin_broadphase("_bullet", name);
  if (name == "grid") return std::make_unique<GridBroadPhase>();
#ifdef CLUMPDEM_HAVE_ODE
  if (name == "ode" || name == "ode_hash" || name == "ode_sap") return plugin_broadphase("_ode", name);
#endif
  if (name == "brute_force") return std::make_unique<BruteForceBroadPhase>();
  fail("unknown broadphase '", name, "' (choose 'bullet', 'bullet_sap', 'grid', ",
#ifdef CLUMPDEM_HAVE_ODE
       "'ode', 'ode_sap', ",
#endif
       "or 'brute_force')");
}

// The broadphase names this build knows (first: the World's default).
std::vector<std::string> broadphase_names() {
  return {"bullet",     "bullet_sap", "grid",
#ifdef CLUMPDEM_HAVE_ODE
          "ode",        "ode_sap",
#endif
          "brute_force"};
}

// Benchmark helper: one broadphase of that name, one untimed call (so kept state is warm),
// then `repeats` timed calls alternating between a copy of the boxes each moved by up to 2%
// of its size and the boxes themselves (as boxes move between neighbour rebuilds; a back end
// that keeps state pays for the updates), GIL released. Returns (seconds per call, pairs of
// the boxes as given).
py::tuple time_broadphase(const std::string& name,
                          const py::array_t<double, py::array::c_style | py::array::forcecast>& lower,
                          const py::array_t<double, py::array::c_style | py::array::forcecast>& upper, int repeats) {
  if (lower.ndim() != 2 || lower.shape(1) != 3 || upper.ndim() != 2 || upper.shape(1) != 3 ||
      lower.shape(0) != upper.shape(0))
    fail("lower and upper must be (n, 3) arrays of the same shape");
  if (repeats < 1) fail("repeats must be at least 1 (got ", repeats, ")");
  std::vector<Aabb> boxes(lower.shape(0)), moved(lower.shape(0));
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto unit = [&state] {  // deterministic, in [-1, 1)
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-52 - 1.0;
  };
  for (py::ssize_t i = 0; i < lower.shape(0); ++i) {
    boxes[i] = Aabb{Vec3(lower.at(i, 0), lower.at(i, 1), lower.at(i, 2)),
                    Vec3(upper.at(i, 0), upper.at(i, 1), upper.at(i, 2))};
    const Vec3 d = 0.02 * (boxes[i].upper - boxes[i].lower).cwiseProduct(Vec3(unit(), unit(), unit()));
    moved[i] = Aabb{boxes[i].lower + d, boxes[i].upper + d};
  }
  auto bp = make_broadphase(name);
  std::vector<std::pair<int, int>> pairs;
  double seconds = 0.0;
  {
    py::gil_scoped_release release;
    bp->find_pairs(boxes, pairs);
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < repeats; ++r) bp->find_pairs(r % 2 == 0 ? moved : boxes, pairs);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;
    bp->find_pairs(boxes, pairs);
  }
  return py::make_tuple(seconds, static_cast<py::ssize_t>(pairs.size()));
}

// Build options from the keyword arguments shared by every template generator.
BuildOptions build_options(double sparsity, const std::string& algorithm, int max_spheres, double target_volume_error,
                           const std::string& mass_from, int mass_accuracy, double max_memory) {
  BuildOptions o;
  o.max_memory = max_memory;
  o.placement.sparsity = sparsity;
  if (algorithm == "medial")
    o.placement.algorithm = PlacementOptions::Algorithm::medial;
  else if (algorithm == "surface")
    o.placement.algorithm = PlacementOptions::Algorithm::surface;
  else
    fail("unknown algorithm '", algorithm, "' (choose 'medial' or 'surface')");
  o.placement.max_spheres = max_spheres;
  o.placement.target_volume_error = target_volume_error;
  if (mass_from == "solid")
    o.mass_source = BuildOptions::MassSource::solid;
  else if (mass_from == "union")
    o.mass_source = BuildOptions::MassSource::union_of_spheres;
  else
    fail("unknown mass_from '", mass_from, "' (choose 'solid' or 'union')");
  o.mass_accuracy = mass_accuracy;
  o.validate();
  return o;
}

// A file name from Python as the file system's bytes: str (undecodable bytes kept by
// os.fsencode's surrogateescape), bytes or os.PathLike; the C++ side refuses NUL bytes.
std::string fs_path(const py::object& path, const char* what) {
  try {
    return py::module_::import("os").attr("fsencode")(path).cast<std::string>();
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_TypeError)) throw;
    fail(what, " must be a str, bytes or os.PathLike (got ",
         py::str(py::type::of(path).attr("__name__")).cast<std::string>(), ")");
  }
}

// Builds with the GIL released (voxelisation, placement and integration take seconds), in a
// ProgressScope whose callback takes the GIL about every 0.1 s: it polls for signals (Ctrl-C
// cancels the build, and the KeyboardInterrupt reaches Python) and calls `progress`, which is
// None (a bar on stderr when it is a terminal), False (nothing), True (the bar) or a callable
// f(fraction) that returns False to cancel (RuntimeError) or raises to abort (its exception).
std::shared_ptr<Template> build(const std::function<SolidSource()>& make_solid, const Material& material,
                                const BuildOptions& o, const py::object& progress) {
  py::object fn;
  py::object bar;
  if (progress.is_none() ? py::module_::import("sys").attr("stderr").attr("isatty")().cast<bool>()
                         : (PyBool_Check(progress.ptr()) && progress.cast<bool>())) {
    bar = py::module_::import("clumpdem").attr("_ProgressBar")("template");
    fn = bar;
  } else if (!progress.is_none() && !PyBool_Check(progress.ptr())) {
    if (!PyCallable_Check(progress.ptr()))
      fail("progress must be None, True, False or a callable f(fraction) (got ",
           py::str(py::type::of(progress).attr("__name__")).cast<std::string>(), ")");
    fn = progress;
  }
  bool python_error = false;  // the callback left a Python exception to raise
  const ProgressCallback callback = [&](double fraction) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      python_error = true;
      return false;
    }
    if (!fn) return true;
    try {
      const py::object r = fn(fraction);
      return r.ptr() != Py_False;
    } catch (py::error_already_set& e) {
      e.restore();
      python_error = true;
      return false;
    }
  };
  try {
    py::gil_scoped_release release;
    ProgressScope scope(callback, "template generation");
    return std::const_pointer_cast<Template>(build_template(make_solid(), material, o));
  } catch (const Cancelled&) {
    if (python_error) {
      py::error_already_set err;  // takes the callback's exception (KeyboardInterrupt, ...)
      if (bar) bar.attr("close")();
      throw err;
    }
    if (bar) bar.attr("close")();
    throw;
  } catch (...) {
    if (bar) bar.attr("close")();
    throw;
  }
}

// A 3-D boolean or integer array (nonzero = occupied) as a voxel grid.
VoxelGrid grid_from_array(const py::array& a, double voxel_size, const Vec3& origin, const BuildOptions& o) {
  if (a.ndim() != 3) fail("occupancy must be a 3-D array (got ", a.ndim(), " dimensions)");
  const char kind = a.dtype().kind();
  if (kind != 'b' && kind != 'u' && kind != 'i')
    fail("occupancy must be a boolean or integer array (got dtype kind '", kind, "'); threshold it first");
  for (int d = 0; d < 3; ++d)
    if (a.shape(d) < 1 || a.shape(d) > 1048576)
      fail("occupancy shape must be three sizes in [1, 1048576] (got (", a.shape(0), ", ", a.shape(1), ", ", a.shape(2),
           "))");
  // Before the copy below: the least any build from this grid needs (no voxel occupied).
  check_build_memory("occupancy array", static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                     static_cast<int>(a.shape(2)), 0.0, o);
  auto flags = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a.attr("astype")("bool"));
  std::vector<std::uint8_t> occ(flags.data(), flags.data() + flags.size());
  return VoxelGrid::make(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(2)),
                         voxel_size, origin, std::move(occ));
}

py::dict report_dict(const Template& t) {
  const QualityReport& r = t.report();
  py::dict d;
  d["valid"] = r.valid;
  d["n_spheres"] = t.n_spheres();
  d["source_volume"] = r.source_volume;
  d["clump_volume"] = r.clump_volume;
  d["clump_volume_error_bound"] = r.clump_volume_error_bound;
  d["volume_error"] = r.volume_error;
  d["source_principal_inertia"] = r.source_principal_inertia;
  d["clump_principal_inertia"] = r.clump_principal_inertia;
  d["inertia_error"] = r.inertia_error;
  d["surface_deviation_rms"] = r.surface_deviation_rms;
  d["surface_deviation_max"] = r.surface_deviation_max;
  d["smoothness"] = r.smoothness;
  d["generation_time"] = r.generation_time;
  d["mass_source"] = r.mass_source;
  d["mass_accuracy"] = r.mass_accuracy;
  return d;
}

// World.set_interaction(a, b, **keywords): every keyword from the registration table
// (contact_models.hpp), so that the names, defaults and messages are the C++ ones.
void set_interaction(World& w, const Material& a, const Material& b, const py::kwargs& kwargs) {
  std::map<std::string, py::object> given;
  for (const auto& item : kwargs)
    if (!item.second.is_none())
      given[py::cast<std::string>(item.first)] = py::reinterpret_borrow<py::object>(item.second);
  auto number = [&](const std::string& name) {
    try {
      return py::cast<double>(given.at(name));
    } catch (const py::cast_error&) {
      fail(name, " must be a number (got ", py::str(given.at(name)).cast<std::string>(), ")");
    }
  };
  auto take = [&](const std::string& name) {
    const double v = number(name);
    given.erase(name);
    return v;
  };
  if (given.count("restitution") == given.count("damping_ratio"))
    fail("set_interaction needs exactly one of restitution= or damping_ratio=");
  const double friction = given.count("friction") ? take("friction") : 0.0;
  const bool has_zt = given.count("tangential_damping_ratio") > 0;
  const double zt = has_zt ? take("tangential_damping_ratio") : -1.0;
  if (has_zt && !(zt >= 0.0)) fail("tangential damping ratio must be >= 0 (got ", zt, ")");
  bool clamp = false;
  if (given.count("clamp_normal_force")) {
    clamp = py::cast<bool>(given.at("clamp_normal_force"));
    given.erase("clamp_normal_force");
  }
  Interaction it = given.count("restitution")
                       ? Interaction::from_restitution(take("restitution"), friction, zt, clamp)
                       : Interaction::from_damping_ratio(take("damping_ratio"), friction, zt, clamp);
  for (const char* kind : contact_model_kinds()) {
    const std::string key = std::string(kind) + "_model";
    if (!given.count(key)) continue;
    if (!py::isinstance<py::str>(given.at(key))) fail(key, " must be a string naming a ", kind, " model");
    it.set_model(kind, py::cast<std::string>(given.at(key)));
    given.erase(key);
  }
  std::vector<std::string> keywords{"clamp_normal_force"};
  for (const char* kind : contact_model_kinds())
    if (std::string(kind) != "damping") keywords.push_back(std::string(kind) + "_model");
  for (const ContactParameter& p : contact_parameters()) keywords.push_back(p.name);
  for (const auto& [name, value] : given) {
    bool known = false;
    for (const std::string& k : keywords) known = known || k == name;
    if (!known) {
      std::string list;
      for (const std::string& k : keywords) list += (list.empty() ? "" : ", ") + k;
      fail("set_interaction got an unknown keyword '", name, "'; the keywords are ", list);
    }
    it.set(name, number(name));
  }
  w.set_interaction(a, b, it);
}

// The registration table as Python data.
py::list contact_models_table() {
  std::map<std::string, const ContactParameter*> params;
  for (const ContactParameter& p : contact_parameters()) params[p.name] = &p;
  py::list out;
  for (const ContactSubModel& m : contact_sub_models()) {
    py::list ps;
    for (const char* name : m.parameters) {
      const ContactParameter& p = *params.at(name);
      py::dict d;
      d["name"] = p.name;
      d["unit"] = p.unit;
      d["default"] = std::isnan(p.default_value) ? py::object(py::none()) : py::object(py::float_(p.default_value));
      d["min"] = p.min;
      d["max"] = p.max;
      d["min_open"] = p.min_open;
      bool required = false;
      for (const char* r : m.required) required = required || std::string(r) == name;
      d["required"] = required;
      d["description"] = p.description;
      ps.append(d);
    }
    py::dict d;
    d["kind"] = m.kind;
    d["name"] = m.name;
    d["description"] = m.description;
    d["source"] = m.source;
    d["history"] = m.history;
    d["parameters"] = ps;
    out.append(d);
  }
  return out;
}
// --- World.step / _run: signals and the guards' warnings (docs/python-api.md "Run-time guards")
// While the engine runs with the GIL released, SIGINT and SIGTERM set a flag that step()
// polls once per step (World::set_interrupt_flag): the run stops at a step boundary with the
// writers flushed. Then SIGINT goes to Python's own handler (KeyboardInterrupt by default);
// SIGTERM, when its disposition was the default (terminate), becomes a RuntimeError, else it
// goes to the handler installed. Only in the main thread, which alone receives Python signals.
std::atomic<int> g_signal{0};
extern "C" void record_signal(int sig) { g_signal.store(sig); }

class SignalScope {
 public:
  SignalScope() {
    py::object threading = py::module_::import("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
    g_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = record_signal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 2; ++k) {
      sigaction(kSignals[k], nullptr, &old_[k]);
      installed_[k] = old_[k].sa_handler != SIG_IGN && sigaction(kSignals[k], &sa, nullptr) == 0;
    }
  }
  ~SignalScope() { restore(); }
  void restore() {
    for (int k = 0; k < 2; ++k)
      if (installed_[k]) sigaction(kSignals[k], &old_[k], nullptr);
    installed_[0] = installed_[1] = false;
  }
  bool active() const { return installed_[0] || installed_[1]; }
  // After an Interrupted: the handlers restored, the signal handed on (GIL held).
  [[noreturn]] void hand_on(const Interrupted& e) {
    const int sig = e.signal;
    const bool default_term = sig == SIGTERM && old_[1].sa_handler == SIG_DFL;
    restore();
    if (!default_term) {
      std::raise(sig);  // to Python's C-level handler, which schedules its Python-level one
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    throw std::runtime_error(std::string(e.what()) + (sig == SIGTERM ? " (SIGTERM)" : ""));
  }

 private:
  static constexpr int kSignals[2] = {SIGINT, SIGTERM};
  struct sigaction old_[2]{};
  bool installed_[2] = {false, false};
};

// The guards' new warnings as Python RuntimeWarnings (GIL held).
void emit_warnings(World& w) {
  for (const std::string& msg : w.take_new_warnings())
    if (PyErr_WarnEx(PyExc_RuntimeWarning, msg.c_str(), 2) != 0) throw py::error_already_set();
}

template <class F>
void run_guarded(World& w, F&& f) {
  SignalScope signals;
  if (signals.active()) w.set_interrupt_flag(&g_signal);
  try {
    {
      py::gil_scoped_release release;
      f();
    }
    w.set_interrupt_flag(nullptr);
  } catch (const Interrupted& e) {
    w.set_interrupt_flag(nullptr);
    emit_warnings(w);
    signals.hand_on(e);
  } catch (...) {
    w.set_interrupt_flag(nullptr);
    emit_warnings(w);
    throw;
  }
  emit_warnings(w);
}

int checked_threads(int threads) {
  if (threads < 1) fail("threads must be >= 1 (got ", threads, ")");
  if (World::has_openmp() && threads > World::max_threads())
    fail("threads = ", threads, " exceeds the cap of ", World::max_threads(),
         " (4 x the processors the OpenMP runtime sees, at most its thread limit)");
  return threads;
}

LostBodies lost_mode(const std::string& name) {
  if (name == "error") return LostBodies::error;
  if (name == "warn") return LostBodies::warn;
  if (name == "freeze") return LostBodies::freeze;
  fail("lost must be 'error', 'warn' or 'freeze' (got '", name, "')");
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "clumpdem: discrete element method for clumps of spheres (compiled core)";
  m.def("contact_models", &contact_models_table,
        "The contact sub-models and their parameters (the registration table): a list of dicts with kind, name, "
        "description, source, history (doubles per contact) and parameters (name, unit, default, min, max, "
        "min_open, required, description).");
  m.def("broadphase_names", &broadphase_names, "Broadphase names World(broadphase=...) accepts in this build.");
  m.def("time_broadphase", &time_broadphase, py::arg("name"), py::arg("lower"), py::arg("upper"),
        py::arg("repeats") = 10,
        "Benchmark helper: seconds per find_pairs call of broadphase `name` on the (n, 3) box corners, and the pair "
        "count.");

  // --- Material ---------------------------------------------------------------------------
  py::class_<Material>(m, "Material", "An elastic material (SI units). Copies are the same material.")
      .def(py::init([](double young_modulus, double poisson_ratio, double density, const std::string& name) {
             return Material::make(young_modulus, poisson_ratio, density, name);
           }),
           py::kw_only(), py::arg("young_modulus"), py::arg("poisson_ratio"), py::arg("density"), py::arg("name") = "")
      .def_static("rigid", &Material::rigid, py::arg("name") = "",
                  "A rigid wall material (infinite Young's modulus): E* and G* are the sphere's alone.")
      .def_readonly("young_modulus", &Material::young_modulus, "Pa")
      .def_readonly("poisson_ratio", &Material::poisson_ratio)
      .def_readonly("density", &Material::density, "kg/m^3")
      .def_readonly("name", &Material::name)
      .def_readonly("id", &Material::id)
      .def_property_readonly("is_rigid", &Material::is_rigid)
      .def_property_readonly("shear_modulus", &Material::shear_modulus, "Pa")
      .def("__eq__", [](const Material& a, const Material& b) { return a.id == b.id; })
      .def("__hash__", [](const Material& a) { return a.id; })
      .def("__repr__", [](const Material& a) {
        return "Material(name='" + a.name +
               "', young_modulus=" + py::repr(py::float_(a.young_modulus)).cast<std::string>() +
               ", poisson_ratio=" + py::repr(py::float_(a.poisson_ratio)).cast<std::string>() +
               ", density=" + py::repr(py::float_(a.density)).cast<std::string>() + ")";
      });

  // --- Template ---------------------------------------------------------------------------
  py::class_<Template, std::shared_ptr<Template>>(
      m, "Template", "A clump template: member spheres in the principal frame (origin at the centre of mass).")
      .def_static(
          "sphere",
          [](double radius, const Material& material) {
            return std::const_pointer_cast<Template>(Template::sphere(radius, material));
          },
          py::kw_only(), py::arg("radius"), py::arg("material"), "A single sphere of `radius` (m).")
      .def_static(
          "from_spheres",
          [](py::array_t<double, py::array::c_style | py::array::forcecast> centers, std::vector<double> radii,
             const Material& material, std::optional<double> mass, std::optional<Vec3> center_of_mass,
             std::optional<Mat3> inertia, int mass_accuracy, const std::string& mass_from) {
            const std::vector<Vec3> c = to_points(centers);
            const bool user = mass || center_of_mass || inertia;
            if (user) {
              // User-given mass properties: all three.
              if (!mass || !center_of_mass || !inertia)
                fail(
                    "from_spheres needs all of mass=, center_of_mass= and inertia= (3x3 about the centre of mass, "
                    "in the frame of the centres), or none of them for the union of the spheres");
              MassProperties mp;
              mp.mass = *mass;
              mp.center_of_mass = *center_of_mass;
              mp.inertia = *inertia;
              return std::const_pointer_cast<Template>(Template::from_spheres(c, radii, material, mp));
            }
            if (mass_from == "naive_sum") {
              // Only for comparison: overlaps counted as many times as they overlap.
              auto t = Template::from_spheres(c, radii, material,
                                              naive_sphere_sum_mass_properties(c, radii, material.density));
              return std::const_pointer_cast<Template>(
                  t->with_metadata({{"source", "spheres"}, {"mass_properties", "naive_sum"}}, QualityReport{}));
            }
            if (mass_from != "union") fail("unknown mass_from '", mass_from, "' (choose 'union' or 'naive_sum')");
            py::gil_scoped_release release;
            return std::const_pointer_cast<Template>(template_from_sphere_union(c, radii, material, mass_accuracy));
          },
          py::arg("centers"), py::arg("radii"), py::arg("material"), py::kw_only(), py::arg("mass") = py::none(),
          py::arg("center_of_mass") = py::none(), py::arg("inertia") = py::none(), py::arg("mass_accuracy") = 7,
          py::arg("mass_from") = "union",
          "Member spheres (n, 3) m and radii (n) m in any frame. With mass= (kg), center_of_mass= (m) and "
          "inertia= (3x3, kg m^2, about the centre of mass) in that frame, those are used; without them, the mass "
          "properties of the union of the spheres, integrated at mass_accuracy (the paper's h).")
      .def_static(
          "from_voxels",
          [](const py::array& occupancy, double voxel_size, const Material& material, Vec3 origin, double sparsity,
             const std::string& algorithm, int max_spheres, double target_volume_error, const std::string& mass_from,
             int mass_accuracy, double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            const VoxelGrid grid = grid_from_array(occupancy, voxel_size, origin, o);
            return build([&] { return solid_from_voxels(grid, o); }, material, o, progress);
          },
          py::arg("occupancy"), py::kw_only(), py::arg("voxel_size"), py::arg("material"),
          py::arg("origin") = Vec3::Zero(), py::arg("sparsity") = 30.0, py::arg("algorithm") = "medial",
          py::arg("max_spheres") = 0, py::arg("target_volume_error") = 0.0, py::arg("mass_from") = "solid",
          py::arg("mass_accuracy") = 7, py::arg("max_memory") = 2147483648.0, py::arg("progress") = py::none(),
          "A clump filling a 3-D occupancy array (nonzero = solid; axis 0 along x), voxels of voxel_size m.")
      .def_static(
          "from_mesh",
          [](const py::object& path_arg, const Material& material, int dim, double scale, double sparsity,
             const std::string& algorithm, int max_spheres, double target_volume_error, const std::string& mass_from,
             int mass_accuracy, double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            if (!(scale > 0.0) || !std::isfinite(scale)) fail("scale must be positive and finite (got ", scale, ")");
            const std::string path = fs_path(path_arg, "mesh path");
            TriangleMesh mesh = TriangleMesh::read(path);
            for (Vec3& v : mesh.vertices) v *= scale;
            for (const Vec3& v : mesh.vertices)
              if (!v.allFinite())
                fail("mesh file '", printable_name(path), "': a vertex is not finite after scaling by ", scale);
            return build([&] { return solid_from_mesh(mesh, dim, path, o); }, material, o, progress);
          },
          py::arg("path"), py::kw_only(), py::arg("material"), py::arg("dim") = 16, py::arg("scale") = 1.0,
          py::arg("sparsity") = 30.0, py::arg("algorithm") = "medial", py::arg("max_spheres") = 0,
          py::arg("target_volume_error") = 0.0, py::arg("mass_from") = "solid", py::arg("mass_accuracy") = 7,
          py::arg("max_memory") = 2147483648.0, py::arg("progress") = py::none(),
          "A clump from a closed triangle mesh (STL ASCII/binary, OBJ), voxelised with dim voxels along its "
          "largest extent; coordinates times scale give metres.")
      .def_static(
          "ellipsoid",
          [](Vec3 semi_axes, const Material& material, int dim, double sparsity, const std::string& algorithm,
             int max_spheres, double target_volume_error, const std::string& mass_from, int mass_accuracy,
             double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            const Shape shape = Shape::ellipsoid(semi_axes);
            return build([&] { return solid_from_shape(shape, dim, o); }, material, o, progress);
          },
          py::kw_only(), py::arg("semi_axes"), py::arg("material"), py::arg("dim") = 16, py::arg("sparsity") = 30.0,
          py::arg("algorithm") = "medial", py::arg("max_spheres") = 0, py::arg("target_volume_error") = 0.0,
          py::arg("mass_from") = "solid", py::arg("mass_accuracy") = 7, py::arg("max_memory") = 2147483648.0,
          py::arg("progress") = py::none())
      .def_static(
          "box",
          [](Vec3 edges, const Material& material, int dim, double sparsity, const std::string& algorithm,
             int max_spheres, double target_volume_error, const std::string& mass_from, int mass_accuracy,
             double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            const Shape shape = Shape::box(edges);
            return build([&] { return solid_from_shape(shape, dim, o); }, material, o, progress);
          },
          py::kw_only(), py::arg("edges"), py::arg("material"), py::arg("dim") = 16, py::arg("sparsity") = 30.0,
          py::arg("algorithm") = "medial", py::arg("max_spheres") = 0, py::arg("target_volume_error") = 0.0,
          py::arg("mass_from") = "solid", py::arg("mass_accuracy") = 7, py::arg("max_memory") = 2147483648.0,
          py::arg("progress") = py::none())
      .def_static(
          "cylinder",
          [](double radius, double length, const Material& material, int dim, double sparsity,
             const std::string& algorithm, int max_spheres, double target_volume_error, const std::string& mass_from,
             int mass_accuracy, double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            const Shape shape = Shape::cylinder(radius, length);
            return build([&] { return solid_from_shape(shape, dim, o); }, material, o, progress);
          },
          py::kw_only(), py::arg("radius"), py::arg("length"), py::arg("material"), py::arg("dim") = 16,
          py::arg("sparsity") = 30.0, py::arg("algorithm") = "medial", py::arg("max_spheres") = 0,
          py::arg("target_volume_error") = 0.0, py::arg("mass_from") = "solid", py::arg("mass_accuracy") = 7,
          py::arg("max_memory") = 2147483648.0, py::arg("progress") = py::none(), "Axis along z.")
      .def_static(
          "sphere_clump",
          [](double radius, const Material& material, int dim, double sparsity, const std::string& algorithm,
             int max_spheres, double target_volume_error, const std::string& mass_from, int mass_accuracy,
             double max_memory, const py::object& progress) {
            const BuildOptions o = build_options(sparsity, algorithm, max_spheres, target_volume_error, mass_from,
                                                 mass_accuracy, max_memory);
            const Shape shape = Shape::sphere(radius);
            return build([&] { return solid_from_shape(shape, dim, o); }, material, o, progress);
          },
          py::kw_only(), py::arg("radius"), py::arg("material"), py::arg("dim") = 16, py::arg("sparsity") = 30.0,
          py::arg("algorithm") = "medial", py::arg("max_spheres") = 0, py::arg("target_volume_error") = 0.0,
          py::arg("mass_from") = "solid", py::arg("mass_accuracy") = 7, py::arg("max_memory") = 2147483648.0,
          py::arg("progress") = py::none(), "A clump approximating a sphere (the paper's P(dim, sparsity)).")
      .def_static(
          "load",
          [](const std::string& path) {
            return std::const_pointer_cast<Template>(
                handoff::take<TemplatePtr>(handoff::plugin("_hdf5").attr("load_template")(path), handoff::template_));
          },
          py::arg("path"), "Reads a template file written by save().")
      .def(
          "save",
          [](const std::shared_ptr<Template>& t, const std::string& path) {
            handoff::plugin("_hdf5").attr("save_template")(handoff::give(TemplatePtr(t), handoff::template_), path);
          },
          py::arg("path"))
      .def(
          "export_yade",
          [](const Template& t, const py::object& path) { write_yade_clumps(t, fs_path(path, "export path")); },
          py::arg("path"), "Member spheres for YADE's ymport.textClumps (x y z r clumpId).")
      .def(
          "export_liggghts",
          [](const Template& t, const py::object& path) {
            write_liggghts_multisphere(t, fs_path(path, "export path"));
          },
          py::arg("path"), "Member spheres for LIGGGHTS' fix particletemplate/multisphere (x y z r).")
      .def("report", &report_dict, "Quality report: volumes, errors, surface deviation, smoothness, time.")
      .def_property_readonly("provenance", &Template::provenance, "source, algorithm, parameters")
      .def_property_readonly(
          "volume",
          [](const Template& t) {
            return t.report().valid ? t.report().clump_volume : t.mass() / t.material().density;
          },
          "m^3: the union's integrated volume for generated templates, else mass / density")
      .def_property_readonly("n_spheres", &Template::n_spheres)
      .def_property_readonly(
          "sphere_centers", [](const Template& t) { return to_array(t.sphere_centers()); },
          "(n, 3) m, principal frame (copy)")
      .def_property_readonly(
          "sphere_radii", [](const Template& t) { return to_array_1d(t.sphere_radii()); }, "(n) m (copy)")
      .def_property_readonly("mass", &Template::mass, "kg")
      .def_property_readonly("principal_inertia", &Template::principal_inertia, "(3) kg m^2")
      .def_property_readonly("input_rotation", &Template::input_rotation,
                             "3x3: p_input = input_rotation @ p_body + input_center_of_mass")
      .def_property_readonly("input_center_of_mass", &Template::input_center_of_mass, "(3) m, input frame")
      .def_property_readonly("bounding_radius", &Template::bounding_radius, "m")
      .def_property_readonly("material", &Template::material);

  // --- World ------------------------------------------------------------------------------
  py::class_<World> world(m, "World", "The simulation: bodies, walls, interactions, integrator, recording.");
  world
      .def(py::init([](Vec3 gravity, const std::string& broadphase, std::optional<int> threads) {
             auto w = std::make_unique<World>(gravity);
             w->set_broadphase(make_broadphase(broadphase));
             w->threads = checked_threads(threads.value_or(w->threads));  // default: CLUMPDEM_THREADS or 1
             return w;
           }),
           py::kw_only(), py::arg("gravity") = Vec3(0, 0, -9.81), py::arg("broadphase") = "grid",
           py::arg("threads") = py::none())
      .def_property(
          "threads", [](const World& w) { return w.threads; },
          [](World& w, int threads) { w.threads = checked_threads(threads); },
          "threads used by step() (OpenMP); results do not depend on it; at most World.max_threads")
      .def_property_readonly_static("max_threads", [](py::object) { return World::max_threads(); })
      .def_readwrite("check_finite", &World::check_finite,
                     "stop at non-finite forces, torques or states with a RuntimeError (default on)")
      .def_readwrite("allow_initial_overlap", &World::allow_initial_overlap,
                     "start even when initial overlaps exceed max_initial_overlap (default off)")
      .def_readwrite("max_initial_overlap", &World::max_initial_overlap,
                     "largest initial overlap accepted, relative to the smaller radius (default 0.1)")
      .def_readwrite("warn_overlap", &World::warn_overlap, "warn when an overlap passes overlap_warning (default on)")
      .def_readwrite("overlap_warning", &World::overlap_warning,
                     "overlap relative to the smaller radius that is warned of during the run (default 0.05)")
      .def_readwrite("guard_interval", &World::guard_interval,
                     "steps between the overlap, domain and state checks (default 100)")
      .def_readwrite("check_scales", &World::check_scales,
                     "warn when gravity, radii or material values look implausible (default on)")
      .def(
          "set_domain",
          [](World& w, Vec3 lower, Vec3 upper, const std::string& lost) {
            w.set_domain(lower, upper, lost_mode(lost));
          },
          py::kw_only(), py::arg("lower"), py::arg("upper"), py::arg("lost") = "error",
          "A domain box: a body whose centre leaves it stops the run ('error'), is warned of ('warn') or is "
          "frozen in place ('freeze'); checked every guard_interval steps.")
      .def("clear_domain", &World::clear_domain)
      .def_property_readonly("lost_bodies", &World::lost_bodies, "bodies found outside the domain box so far")
      .def_property_readonly("lost_body_ids", [](const World& w) { return to_array_1d(w.lost_body_ids()); })
      .def_property_readonly("warnings", &World::warnings, "the guards' warnings so far (oldest first)")
      .def("_steps_for", &World::steps_for, py::arg("duration"), "the step count run(duration) takes")
      .def_property_readonly_static("has_openmp", [](py::object) { return World::has_openmp(); })
      .def_readwrite("vector_kernels", &World::vector_kernels,
                     "whether plain spheres may use the AVX-512/AVX2 kernels (same results bit for bit)")
      .def_property_readonly_static("vector_kernel_isa", [](py::object) { return World::vector_kernel_isa(); })
      .def_property_readonly(
          "stage_times",
          [](const World& w) {
            const World::StageTimes& t = w.stage_times();
            py::dict d;
            d["bodies"] = t.bodies;
            d["broadphase"] = t.broadphase;
            d["neighbor_lists"] = t.neighbor_lists;
            d["contacts"] = t.contacts;
            d["output"] = t.output;
            d["guards"] = t.guards;
            d["steps"] = t.steps;
            return d;
          },
          "wall-clock seconds per stage of step() since the world was made or reset_stage_times()")
      .def("reset_stage_times", &World::reset_stage_times)
      .def("set_interaction", &set_interaction, py::arg("a"), py::arg("b"),
           "Contact law of a material pair (order irrelevant): restitution= or damping_ratio=, friction=, "
           "tangential_damping_ratio=, clamp_normal_force=, the sub-models normal_model= (hertz, hooke), "
           "tangential_model= (mindlin, linear), rolling_model= (none, cdt, epsd), twisting_model= (none, marshall), "
           "cohesion_model= (none, sjkr, jkr, dmt), and their parameters (clumpdem.contact_models(); "
           "docs/method.md \"Contact sub-models\"). A keyword given as None takes its default.")
      .def("add_plane", &World::add_plane, py::kw_only(), py::arg("point"), py::arg("normal"), py::arg("material"))
      .def("add_box", &World::add_box, py::kw_only(), py::arg("lower"), py::arg("upper"), py::arg("material"));
  bind_walls(world);  // add_mesh, wall motions, loads and poses (walls.cpp)
  world

      .def(
          "wall_force", [](const World& w, int wall) { return w.wall_force(wall); }, py::arg("wall"),
          "total contact force on the wall at the last evaluation, N")
      .def(
          "wall_torque", [](const World& w, int wall, Vec3 about) { return w.wall_torque(wall, about); },
          py::arg("wall"), py::kw_only(), py::arg("about") = Vec3::Zero(),
          "torque of the contact forces (and contact couples) on the wall about a point, N m")
      .def(
          "add_body",
          [](World& w, const std::shared_ptr<Template>& t, Vec3 position, Quat orientation, Vec3 velocity,
             Vec3 angular_velocity) { return w.add_body(t, position, orientation, velocity, angular_velocity); },
          py::arg("template"), py::kw_only(), py::arg("position"), py::arg("orientation") = quat_identity(),
          py::arg("velocity") = Vec3::Zero(), py::arg("angular_velocity") = Vec3::Zero())
      .def(
          "remove_bodies",
          [](World& w, const py::object& ids) {
            // A 1-d sequence or array of integers (an empty one of any dtype); floats (NaN
            // included) and booleans are refused, as are values beyond int.
            const py::array a = py::module_::import("numpy").attr("asarray")(ids);
            if (a.ndim() != 1) fail("remove_bodies: ids must be a 1-d sequence of body indices (got ", a.ndim(), " dimensions)");
            const char kind = a.dtype().kind();
            if (a.size() > 0 && kind != 'i' && kind != 'u')
              fail("remove_bodies: ids must be integers (got dtype ", py::str(a.dtype()).cast<std::string>(), ")");
            const auto v = py::array_t<std::int64_t, py::array::forcecast>::ensure(a);
            std::vector<int> out;
            for (py::ssize_t k = 0; k < v.size(); ++k) {
              const std::int64_t b = v.at(k);
              if (b < 0 || b >= w.n_bodies())
                fail("remove_bodies: no body ", b, " (entry ", k, " of the ids; the world has ", w.n_bodies(), " bodies)");
              out.push_back(static_cast<int>(b));
            }
            return to_array_1d(w.remove_bodies(out));
          },
          py::arg("ids"),
          "removes the bodies `ids`; the others keep their order, renumbered compactly (body b becomes b minus the "
          "number of removed ids below it); returns the map old index -> new index (-1: removed)")
      .def("set_external_load", &World::set_external_load, py::arg("body"), py::kw_only(),
           py::arg("force") = Vec3::Zero(), py::arg("torque") = Vec3::Zero())
      .def_property("dt", &World::dt, &World::set_dt, "time step, s")
      .def_readwrite("check_time_step", &World::check_time_step)
      .def_readwrite("filter_buried_contacts", &World::filter_buried_contacts,
                     "skip contacts whose member surface lies inside another member of the same clump (default on)")
      .def_readwrite("body_pair_damping", &World::body_pair_damping,
                     "damp the sphere contacts of a body pair as one contact of their summed stiffness (default off)")
      .def_readwrite("skin", &World::skin, "Verlet skin, m (0: 0.2 x the smallest radius)")
      .def_property_readonly("stability_bound", &World::stability_bound, "s")
      .def_property_readonly("broadphase", [](const World& w) { return w.broadphase().name(); })
      .def(
          "record",
          [](World& w, const std::string& path, double every, bool overwrite) {
            w.add_writer(handoff::take<std::shared_ptr<Writer>>(
                             handoff::plugin("_hdf5").attr("make_writer")(path, overwrite), handoff::writer),
                         every);
          },
          py::arg("path"), py::kw_only(), py::arg("every"), py::arg("overwrite") = false,
          "Records to the HDF5 file `path` (docs/file-format.md) now and every `every` s; an existing file is "
          "refused unless overwrite=True.")
      .def("close", &World::close_writers, "Closes every recording (the files are complete afterwards).")
      .def(
          "step", [](World& w, long n) { run_guarded(w, [&] { w.step(n); }); }, py::arg("n") = 1)
      .def(
          "_run", [](World& w, double duration) { run_guarded(w, [&] { w.run(duration); }); }, py::arg("duration"))
      .def_property_readonly("time", &World::time, "s")
      .def_property_readonly("step_count", &World::step_count)
      .def_property_readonly("gravity", &World::gravity)
      .def_property_readonly("n_bodies", &World::n_bodies)
      .def_property_readonly("n_spheres", &World::n_spheres)
      .def_property_readonly("neighbor_rebuilds", &World::neighbor_rebuilds)
      .def_property_readonly("sphere_pair_candidates", &World::sphere_pair_candidates,
                             "sphere-sphere pairs in the neighbour list (distance tests per step)")
      .def_property_readonly("wall_pair_candidates", &World::wall_pair_candidates,
                             "sphere-wall pairs in the neighbour list (distance tests per step)")
      .def_property_readonly(
          "body_position", [](const World& w) { return to_array(w.body_position()); },
          "(N, 3) m, centres of mass (copy)")
      .def_property_readonly(
          "body_orientation", [](const World& w) { return to_array(w.body_orientation()); },
          "(N, 4) (w, x, y, z), principal frame to world (copy)")
      .def_property_readonly(
          "body_velocity", [](const World& w) { return to_array(w.body_velocity()); }, "(N, 3) m/s (copy)")
      .def_property_readonly(
          "body_angular_velocity", [](const World& w) { return to_array(w.body_angular_velocity()); },
          "(N, 3) rad/s, world frame (copy)")
      .def_property_readonly(
          "body_angular_momentum", [](const World& w) { return to_array(w.body_angular_momentum()); },
          "(N, 3) kg m^2/s, world frame, about the centre of mass (copy)")
      .def_property_readonly(
          "body_force", [](const World& w) { return to_array(w.body_force()); }, "(N, 3) N (copy)")
      .def_property_readonly(
          "body_torque", [](const World& w) { return to_array(w.body_torque()); }, "(N, 3) N m (copy)")
      .def_property_readonly("body_template", [](const World& w) { return to_array_1d(w.body_template()); })
      .def_property_readonly(
          "sphere_position", [](const World& w) { return to_array(w.sphere_position()); }, "(S, 3) m (copy)")
      .def_property_readonly("sphere_radius", [](const World& w) { return to_array_1d(w.sphere_radius()); })
      .def_property_readonly("sphere_body", [](const World& w) { return to_array_1d(w.sphere_body()); })
      .def("kinetic_energy", &World::kinetic_energy, "J")
      .def("potential_energy", &World::potential_energy, "J")
      .def(
          "contacts",
          [](const World& w) {
            // Arrays of the active contacts: body (K, 2), sphere (K, 2), wall (K), point, normal, force (K, 3), overlap
            // (K).
            const auto cs = w.contacts();
            const py::ssize_t k = static_cast<py::ssize_t>(cs.size());
            py::array_t<int> body({k, py::ssize_t(2)}), sphere({k, py::ssize_t(2)}), wall(k);
            py::array_t<double> point({k, py::ssize_t(3)}), normal({k, py::ssize_t(3)}), force({k, py::ssize_t(3)}),
                overlap(k), rolling({k, py::ssize_t(3)}), twisting({k, py::ssize_t(3)}), cohesion(k);
            auto rl = rolling.mutable_unchecked<2>(), tw = twisting.mutable_unchecked<2>();
            auto co = cohesion.mutable_unchecked<1>();
            auto b = body.mutable_unchecked<2>(), s = sphere.mutable_unchecked<2>();
            auto wl = wall.mutable_unchecked<1>();
            auto p = point.mutable_unchecked<2>(), n = normal.mutable_unchecked<2>(), f = force.mutable_unchecked<2>();
            auto o = overlap.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < k; ++i) {
              const ContactRecord& c = cs[i];
              b(i, 0) = c.body_a, b(i, 1) = c.body_b, s(i, 0) = c.sphere_a, s(i, 1) = c.sphere_b, wl(i) = c.wall;
              o(i) = c.overlap;
              co(i) = c.cohesion_force;
              for (int d = 0; d < 3; ++d) p(i, d) = c.point[d], n(i, d) = c.normal[d], f(i, d) = c.force[d];
              for (int d = 0; d < 3; ++d) rl(i, d) = c.rolling_torque[d], tw(i, d) = c.twisting_torque[d];
            }
            py::dict out;
            out["body"] = body, out["sphere"] = sphere, out["wall"] = wall, out["point"] = point;
            out["normal"] = normal, out["overlap"] = overlap, out["force"] = force;
            out["rolling_torque"] = rolling, out["twisting_torque"] = twisting, out["cohesion_force"] = cohesion;
            return out;
          },
          "Active contacts: body/sphere (K, 2) (-1 for a wall), wall (K), point, normal (into body a), force "
          "(on body a) (K, 3), overlap (K), rolling_torque and twisting_torque (couples on body a, K x 3), "
          "cohesion_force (the cohesive part of the normal force, K).")
      .def("state_hash", &World::state_hash,
           "64-bit hash of the bits of the dynamic state (bodies and contact history): equal hashes, equal runs")
      .def(
          "contact_counts",
          [](const World& w) {
            const ContactCounts c = w.count_contacts();
            py::dict out;
            out["sphere_sphere"] = c.sphere_sphere;
            out["sphere_wall"] = c.sphere_wall;
            return out;
          },
          "Numbers of active contacts, without building contacts()'s arrays: sphere_sphere (sphere pairs of two "
          "different bodies), sphere_wall.");
}
