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

// Under ASan (the fuzz build, make sanitize): libhdf5 sizes metadata buffers from the file and
// handles a failed allocation (the reader then refuses the file), so an absurd request from a
// damaged header (terabytes: regressions/template/alloc-211TB-object-header) returns NULL as
// malloc does outside ASan instead of aborting; and libhdf5's own leaks on damaged metadata
// (H5O_protect, H5C_protect) are not this harness's findings (tools/sanitizers/lsan.supp).
// ASAN_OPTIONS / LSAN_OPTIONS from the environment still apply on top.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5_serial.so\n"; }
