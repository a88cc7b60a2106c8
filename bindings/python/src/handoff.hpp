// Handing C++ objects between the extension modules of the package (clumpdem._core and the
// plugin modules _bullet, _ode, _hdf5): a PyCapsule owning a heap-allocated T (a unique_ptr
// or shared_ptr), named after what it holds. The receiving module moves the object out; the
// capsule's destructor then frees the emptied holder. All modules are built in one CMake
// build from the same headers and share one copy of the core (libclumpdem_core.so, see
// bindings/python/CMakeLists.txt), so the types on both sides are the same; calls through
// the object (virtual functions of BroadPhase, Writer) run the code of the module that made it.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <utility>

namespace clumpdem::handoff {

// Capsule names; take() refuses a capsule of another name (ValueError, from PyCapsule_GetPointer).
inline constexpr const char* broadphase = "clumpdem.BroadPhase";       // std::unique_ptr<BroadPhase>
inline constexpr const char* writer = "clumpdem.Writer";               // std::shared_ptr<Writer>
inline constexpr const char* template_ = "clumpdem.Template";          // std::shared_ptr<const Template>
inline constexpr const char* mesh_midphase = "clumpdem.MeshMidphase";  // std::shared_ptr<MeshMidphase>

// A capsule owning a copy of `value` (moved).
template <typename T>
pybind11::capsule give(T value, const char* name) {
  return pybind11::capsule(new T(std::move(value)), name, [](void* p) { delete static_cast<T*>(p); });
}

// Moves the object out of a capsule made by give<T>(..., name); the capsule keeps an empty holder.
template <typename T>
T take(const pybind11::handle& obj, const char* name) {
  void* p = PyCapsule_GetPointer(obj.ptr(), name);  // checks the type and the name
  if (p == nullptr) throw pybind11::error_already_set();
  return std::move(*static_cast<T*>(p));
}

// The plugin module `clumpdem.<name>`, imported on first use (Python caches it).
inline pybind11::module_ plugin(const char* name) {
  return pybind11::module_::import((std::string("clumpdem.") + name).c_str());
}

}  // namespace clumpdem::handoff
