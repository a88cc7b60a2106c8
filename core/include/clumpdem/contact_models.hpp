// The registration table of the contact sub-models: every sub-model's kind and name, the
// parameters it reads (units, defaults, valid ranges), whether it needs history and how much.
// Interaction::set_model()/set() and validate(), the Python keywords of
// World.set_interaction, their error messages and the table in docs/method.md
// ("Contact sub-models", written by tools/contact_model_table.py) all come from it.
// The law itself: core/src/contact/ (one file per sub-model, composed in law.hpp).
#pragma once

#include <string>
#include <vector>

#include "clumpdem/material.hpp"

namespace clumpdem {

// One parameter of the Interaction, read by the sub-models that list it.
struct ContactParameter {
  const char* name;
  const char* unit;
  double Interaction::*field;
  double default_value;
  double min, max;  // the valid range
  bool min_open;    // the range excludes min (> rather than >=)
  const char* description;
};

// One sub-model.
struct ContactSubModel {
  const char* kind;  // "normal", "damping", "tangential", "rolling", "twisting", "cohesion"
  const char* name;
  int code;  // the enum value (NormalModel, ...); damping: 0 restitution, 1 ratio
  const char* description;
  const char* source;
  int history;                          // doubles of history per contact
  std::vector<const char*> parameters;  // names in contact_parameters() it reads
  std::vector<const char*> required;    // those of them that must be > 0 (one of, when several)
};

// The kinds in pipeline order (normal -> damping -> tangential -> rolling -> twisting; cohesion
// adds to the normal force), and the sub-models and parameters.
const std::vector<const char*>& contact_model_kinds();
const std::vector<ContactSubModel>& contact_sub_models();
const std::vector<ContactParameter>& contact_parameters();
// The entry of a kind and name, or of a parameter name; throws std::invalid_argument listing
// what is allowed when there is none.
const ContactSubModel& contact_sub_model(const std::string& kind, const std::string& name);
const ContactParameter& contact_parameter(const std::string& name);
// The sub-model of `kind` an interaction has chosen.
const ContactSubModel& chosen_sub_model(const Interaction& it, const std::string& kind);

}  // namespace clumpdem
