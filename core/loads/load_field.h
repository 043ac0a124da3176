// A field of one of a bicycle's added loads, named as a study variable or sweep axis names it
// (docs/STUDIES.md, "Loads as study variables"):
//
//   "loads[<i>].mass"         kg, >= 0
//   "loads[<i>].position.x"   m, forward
//   "loads[<i>].position.z"   m, down (negative: above the ground)
//
// where <i> indexes the "loads" list of the design (core/loads/loads_input.h) from 0. y is not a
// variable: the loads of a frame must stay symmetric about the x-z plane, and a load varied alone
// must be symmetric by itself (on the plane, no product of inertia Ixy or Iyz), so that every
// value keeps the bicycle symmetric. A point's parameters are always the loads with the values
// set, combined by add_loads (core/loads/loads.h), the design boundary's one combination.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/loads/loads.h"
#include "core/parameters.h"

namespace bikestab::loads {

enum class LoadQuantity { mass, position_x, position_z };

struct LoadField {
  std::size_t load = 0;  // index into the design's loads
  LoadQuantity quantity = LoadQuantity::mass;
  friend bool operator==(const LoadField&, const LoadField&) = default;
  friend bool operator<(const LoadField& a, const LoadField& b) {
    return a.load != b.load ? a.load < b.load : a.quantity < b.quantity;
  }
};

// True when `name` is spelt as a load field ("loads[" ...), well formed or not: the caller reads
// it with read_load_field rather than as a benchmark parameter.
bool looks_like_load_field(std::string_view name);

// The field `name` of `loads` (the design's loads). Adds an error on `path` (value: the name)
// and returns nullopt when the name is malformed, the index is not one of the loads, the field is
// not mass, position.x or position.z, or the load is not symmetric about the x-z plane by itself.
std::optional<LoadField> read_load_field(std::string_view name, const std::vector<Load>& loads,
                                         const std::string& path, FieldErrors& errors);

// "loads[2].position.x".
std::string load_field_name(const LoadField& f);
// The unit of its values ("kg", "m").
std::string_view load_field_unit(const LoadField& f);

double load_field_value(const std::vector<Load>& loads, const LoadField& f);
void set_load_field(std::vector<Load>& loads, const LoadField& f, double value);

}  // namespace bikestab::loads
