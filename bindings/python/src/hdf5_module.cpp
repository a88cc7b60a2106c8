// clumpdem._hdf5: the HDF5 parts (trajectory writer, template files), imported by
// clumpdem._core on the first World.record, Template.save or Template.load, so that a process
// which never uses them does not map libhdf5 and what it pulls in (libcurl, libcrypto, ...).
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "clumpdem/hdf5_writer.hpp"
#include "clumpdem/template_file.hpp"
#include "handoff.hpp"

namespace py = pybind11;
using namespace clumpdem;

PYBIND11_MODULE(_hdf5, m) {
  m.doc() = "clumpdem: HDF5 writer and template files (private; loaded by clumpdem._core on first use)";
  m.def(
      "make_writer",
      [](const std::string& path, bool overwrite) {
        // Creates the file now: a bad or existing path (without overwrite) fails here, before the run.
        return handoff::give(std::shared_ptr<Writer>(std::make_shared<Hdf5Writer>(path, overwrite)), handoff::writer);
      },
      py::arg("path"), py::arg("overwrite") = false,
      "A capsule owning a new Hdf5Writer (std::shared_ptr<Writer>) writing to path.");
  m.def(
      "load_template", [](const std::string& path) { return handoff::give(load_template(path), handoff::template_); },
      py::arg("path"), "A capsule owning the template (std::shared_ptr<const Template>) read from path.");
  m.def(
      "save_template",
      [](const py::capsule& t, const std::string& path) {
        save_template(*handoff::take<std::shared_ptr<const Template>>(t, handoff::template_), path);
      },
      py::arg("template"), py::arg("path"), "Writes the template of a capsule (as load_template gives) to path.");
}
