// bikestab convert: a bicycle written in another parametrisation, as the 26 benchmark
// parameters (Meijaard et al. 2007 axes: x forward, z down). The JSON output is itself a
// bicycle file (`bikestab band --bike converted.json`).
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/conversion.h"
#include "core/files/bp_bicycle.h"
#include "core/input.h"

namespace bikestab::cli {
namespace {

struct ConvertOptions {
  DesignFlags design;
  std::string to;
  OutputFlags out;
};

int convert_command(const ConvertOptions& o) {
  FieldErrors errors;
  auto bike = read_bike_flag(o.design.bike, errors);
  if (o.to != "benchmark" && o.to != "bicycleparameters")
    errors.add("--to", json_text(o.to),
               "must be \"benchmark\" (the 26 parameters) or \"bicycleparameters\" (a <Name>Benchmark.txt)");
  errors.throw_if_any();

  const Conversion c = convert_to_benchmark(*bike);
  const Params& p = c.params;
  if (o.to == "bicycleparameters") {
    // A BicycleParameters <Name>Benchmark.txt, with the standard deviations the bicycle carries
    // (those of a sevilla bicycle are not converted: none written)
    const bool same = bike->benchmark() != nullptr;
    const Params* std = same && bike->uncertainty ? &bike->uncertainty->std : nullptr;
    std::cout << files::write_benchmark_txt(p, std);
    return 0;
  }
  if (o.out.json) {
    print_json(to_json(c));
    return 0;
  }
  if (o.out.csv) {
    std::cout << "parameter,value,unit,meaning\n";
    for (std::size_t i = 0; i < Params::kCount; ++i)
      std::cout << kParamNames[i] << "," << format_number(p[i]) << "," << csv_cell(std::string(param_unit(i))) << ","
                << csv_cell(std::string(param_meaning(i))) << "\n";
    return 0;
  }
  std::cout << c.name << ": " << c.description << "\n";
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
  cmd->add_option("--to", o->to, "the target: benchmark, or bicycleparameters (a BicycleParameters <Name>Benchmark.txt)")
      ->required()
      ->type_name("benchmark|bicycleparameters");
  add_output_flags(*cmd, o->out, true);
}

}  // namespace

BIKESTAB_COMMANDS(add_convert_command);

}  // namespace bikestab::cli
