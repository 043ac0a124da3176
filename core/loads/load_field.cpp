#include "core/loads/load_field.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/input.h"

namespace bikestab::loads {

namespace {

constexpr std::string_view kPrefix = "loads[";

const char* const kRule =
    "must be one of the 26 benchmark parameters or a field of one of the base's loads: "
    "loads[<i>].mass, loads[<i>].position.x or loads[<i>].position.z";

std::string range_text(std::size_t n) {
  if (n == 0) return "the base design has no loads (give them in base.loads)";
  if (n == 1) return "the base design has 1 load: loads[0]";
  return "the base design has " + std::to_string(n) + " loads: loads[0] to loads[" + std::to_string(n - 1) + "]";
}

}  // namespace

bool looks_like_load_field(std::string_view name) {
  return name.starts_with(kPrefix);
}

std::optional<LoadField> read_load_field(std::string_view name, const std::vector<Load>& loads,
                                         const std::string& path, FieldErrors& errors) {
  const std::string value = json_text(std::string(name));
  if (!looks_like_load_field(name)) {
    errors.add(path, value, kRule);
    return std::nullopt;
  }
  const std::string_view rest = name.substr(kPrefix.size());
  const std::size_t close = rest.find(']');
  std::size_t index = 0;
  const std::string_view digits = rest.substr(0, close);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (close == std::string_view::npos || digits.empty() || ec != std::errc() || end != digits.data() + digits.size() ||
      (digits.size() > 1 && digits[0] == '0')) {
    errors.add(path, value, kRule);
    return std::nullopt;
  }
  LoadField f;
  f.load = index;
  const std::string_view member = rest.substr(close + 1);
  if (member == ".mass") {
    f.quantity = LoadQuantity::mass;
  } else if (member == ".position.x") {
    f.quantity = LoadQuantity::position_x;
  } else if (member == ".position.z") {
    f.quantity = LoadQuantity::position_z;
  } else if (member == ".position.y") {
    errors.add(path, value,
               "a load's y cannot be a study variable: the loads of a frame must stay symmetric about the x-z plane "
               "(vary mass, position.x or position.z)");
    return std::nullopt;
  } else {
    errors.add(path, value, kRule);
    return std::nullopt;
  }
  if (index >= loads.size()) {
    errors.add(path, value, "no such load: " + range_text(loads.size()));
    return std::nullopt;
  }
  // Symmetric by itself: then any mass or x-z position keeps the frame's loads symmetric (their
  // y moment and products of inertia do not depend on it). The tolerance of add_loads.
  const Load& l = loads[index];
  Load unit = l;
  unit.mass = 1;
  const RigidBody b = body_of(unit);
  const double scale = b.inertia.trace() + b.com.squaredNorm();
  const double off = std::max(std::abs(b.inertia(0, 1)), std::abs(b.inertia(1, 2)));
  if (l.position.y() != 0 || off > 1e-9 * scale) {
    errors.add(path, value,
               "loads[" + std::to_string(index) + "] is not symmetric about the x-z plane by itself (y = " +
                   format_number(l.position.y()) +
                   " m, or a rotation that tilts it sideways): varied alone it would make the bicycle asymmetric; "
                   "only a load on the centre plane can be a study variable");
    return std::nullopt;
  }
  return f;
}

std::string load_field_name(const LoadField& f) {
  std::string out = "loads[" + std::to_string(f.load) + "]";
  switch (f.quantity) {
    case LoadQuantity::mass: return out + ".mass";
    case LoadQuantity::position_x: return out + ".position.x";
    case LoadQuantity::position_z: break;
  }
  return out + ".position.z";
}

std::string_view load_field_unit(const LoadField& f) {
  return f.quantity == LoadQuantity::mass ? "kg" : "m";
}

double load_field_value(const std::vector<Load>& loads, const LoadField& f) {
  const Load& l = loads.at(f.load);
  switch (f.quantity) {
    case LoadQuantity::mass: return l.mass;
    case LoadQuantity::position_x: return l.position.x();
    case LoadQuantity::position_z: break;
  }
  return l.position.z();
}

void set_load_field(std::vector<Load>& loads, const LoadField& f, double value) {
  Load& l = loads.at(f.load);
  switch (f.quantity) {
    case LoadQuantity::mass: l.mass = value; return;
    case LoadQuantity::position_x: l.position.x() = value; return;
    case LoadQuantity::position_z: l.position.z() = value; return;
  }
}

}  // namespace bikestab::loads
