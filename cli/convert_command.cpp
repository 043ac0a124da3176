// bikestab convert: a bicycle written in another parametrisation, as the 26 benchmark
// parameters (Meijaard et al. 2007 axes: x forward, z down). The JSON output is itself a
// bicycle file (`bikestab band --bike converted.json`).
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "cli/command.h"
#include "core/input.h"
#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/sevilla.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

struct ConvertOptions {
  DesignFlags design;
  std::string to;
  OutputFlags out;
};

int convert_command(const ConvertOptions& o) {
  FieldErrors errors;
  auto bike = read_bike_flag(o.design.bike, errors);
  if (o.to != "benchmark")
    errors.add("--to", json_text(o.to), "must be \"benchmark\" (the only target parametrisation)");
  errors.throw_if_any();

  Params p;
  std::string how = "already in the benchmark parametrisation; unchanged";
  if (const Params* benchmark = bike->benchmark()) {
    p = *benchmark;
  } else {
    const auto& s = std::get<multibody::SevillaParams>(bike->params);
    const double pitch = multibody::equilibrium_pitch(multibody::model_from_sevilla(s));
    p = multibody::benchmark_from_sevilla(s);
    how = "converted from the sevilla parametrisation by `bikestab convert` at the equilibrium pitch beta = " +
          fmt("%.15g", pitch) + " rad (" + fmt("%.10g", pitch * 180 / std::numbers::pi) +
          " deg, about the y axis, z up); benchmark axes: x forward, y right, z down";
  }
  const std::string name = bike->name + (bike->benchmark() ? "" : " (benchmark)");

  if (o.out.json) {
    print_json(json{
        {"name", name}, {"parametrisation", "benchmark"}, {"description", how}, {"parameters", params_to_json(p)}});
    return 0;
  }
  if (o.out.csv) {
    std::cout << "parameter,value,unit,meaning\n";
    for (std::size_t i = 0; i < Params::kCount; ++i)
      std::cout << kParamNames[i] << "," << format_number(p[i]) << "," << csv_cell(std::string(param_unit(i))) << ","
                << csv_cell(std::string(param_meaning(i))) << "\n";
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

void add_convert_command(CLI::App& app) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = add_command(app, "convert", "a bicycle as the 26 benchmark parameters (the JSON is a bicycle file)",
                              [o] { return convert_command(*o); });
  add_design_flags(*cmd, o->design, false);
  cmd->add_option("--to", o->to, "the target parametrisation: benchmark")->required()->type_name("benchmark");
  add_output_flags(*cmd, o->out, true);
}

}  // namespace

BIKESTAB_COMMANDS(add_convert_command);

}  // namespace bikestab::cli
