// Fuzz harness: HDF5 template files through load_template (Template.load in Python).
#include "clumpdem/template_file.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  clumpdem::fuzz::TempFile file(data, size, ".h5");
  return clumpdem::fuzz::run("template", [&] {
    const clumpdem::TemplatePtr t = clumpdem::load_template(file.path());
    if (!t || t->n_spheres() == 0) std::abort();  // a template or an error, never an empty one
  });
}
