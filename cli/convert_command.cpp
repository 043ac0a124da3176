// bikestab convert: a bicycle written in another parametrisation, as the 26 benchmark
// parameters (Meijaard et al. 2007 axes: x forward, z down). The JSON output is itself a
// bicycle file (`bikestab band --bike converted.json`).
#include <cmath>
#include <iostream>
#include <numbers>

#include "cli/command.h"
#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/sevilla.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

int cmd_convert(int argc, char** argv) {
  const Args a(argc, argv, {"--bike", "--to"}, {"--json"});
  const Bike bike = resolve_bike(a.get("--bike"));
  const std::string to = a.get("--to");
  if (to != "benchmark")
    throw ValidationError({{"--to", "\"" + to + "\"", "must be \"benchmark\" (the only target parametrisation)"}});

  Params p = bike.params;
  std::string how = "already in the benchmark parametrisation; unchanged";
  if (bike.parametrisation == "sevilla") {
    const multibody::SevillaParams s = multibody::sevilla_from_values(bike.values);
    multibody::validate(s);
    const multibody::Whipple model = multibody::model_from_sevilla(s);
    const double pitch = multibody::equilibrium_pitch(model);
    p = multibody::benchmark_from_model(model);
    validate(p);
    how = "converted from the sevilla parametrisation by `bikestab convert` at the equilibrium pitch beta = " +
          fmt("%.15g", pitch) + " rad (" + fmt("%.10g", pitch * 180 / std::numbers::pi) +
          " deg, about the y axis, z up); benchmark axes: x forward, y right, z down";
  }
  const std::string name = bike.name + (bike.parametrisation == "benchmark" ? "" : " (benchmark)");

  if (a.flag("--json")) {
    const json out = {
        {"name", name}, {"parametrisation", "benchmark"}, {"description", how}, {"parameters", params_to_json(p)}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << name << ": " << how << "\n";
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    std::string n(kParamNames[i]), unit(param_unit(i));
    n.resize(6, ' ');
    unit.resize(8, ' ');
    std::cout << "  " << n << fmt("%22.15g", p[i]) << "  " << unit << param_meaning(i) << "\n";
  }
  return 0;
}

}  // namespace

BIKESTAB_COMMAND(convert, "convert --bike BIKE --to benchmark [--json]", cmd_convert);

}  // namespace bikestab::cli
