#include "core/conversion.h"

#include <cstdio>
#include <numbers>
#include <variant>

#include "core/input.h"
#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/sevilla.h"

namespace bikestab {

namespace {

std::string printf_number(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

}  // namespace

Conversion convert_to_benchmark(const Bicycle& b) {
  if (const Params* benchmark = b.benchmark())
    return {b.name, "already in the benchmark parametrisation; unchanged", *benchmark};
  const auto& s = std::get<multibody::SevillaParams>(b.params);
  const double pitch = multibody::equilibrium_pitch(multibody::model_from_sevilla(s));
  return {b.name + " (benchmark)",
          "converted from the sevilla parametrisation by `bikestab convert` at the equilibrium pitch beta = " +
              printf_number("%.15g", pitch) + " rad (" + printf_number("%.10g", pitch * 180 / std::numbers::pi) +
              " deg, about the y axis, z up); benchmark axes: x forward, y right, z down",
          multibody::benchmark_from_sevilla(s)};
}

nlohmann::json to_json(const Conversion& c) {
  return {{"name", c.name},
          {"parametrisation", "benchmark"},
          {"description", c.description},
          {"parameters", params_to_json(c.params)}};
}

}  // namespace bikestab
