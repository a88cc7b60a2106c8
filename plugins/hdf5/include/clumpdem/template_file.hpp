// Template files (HDF5): a clump template with its material, provenance and quality report.
// Layout in docs/file-format.md ("Template files").
#pragma once

#include <string>

#include "clumpdem/template.hpp"

namespace clumpdem {

// Writes `t` to `path` (created or truncated). std::invalid_argument if it cannot be created.
void save_template(const Template& t, const std::string& path);

// Reads a template written by save_template. The material is recreated with the stored
// values (a new material id). std::invalid_argument naming the path and the problem for a
// missing, corrupt or foreign file.
TemplatePtr load_template(const std::string& path);

}  // namespace clumpdem
