// Engine subcommands: presets, eig, band, sweep, matrices.
#include <cmath>
#include <iostream>

#include "cli/command.h"
#include "core/presets.h"
#include "core/results_json.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

void print_json(const json& j) { std::cout << j.dump(2) << "\n"; }

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

int cmd_presets(int argc, char** argv) {
  const Args a(argc, argv, {}, {"--json"});
  if (a.flag("--json")) {
    json list = json::array();
    for (const auto& p : presets())
      list.push_back({{"name", p.name}, {"description", p.description}, {"parametrisation", p.parametrisation}});
    print_json(list);
    return 0;
  }
  for (const auto& p : presets()) std::cout << p.name << "\t" << p.parametrisation << "\t" << p.description << "\n";
  return 0;
}

const std::set<std::string> kBikeOptions = {"--bike", "--model"};

// What every JSON result says about where it came from. Whatever the input parametrisation,
// the matrices and eigenvectors are in the benchmark convention (core/engine.h).
void tag(json& j, const Bike& bike, Model model) {
  j["model"] = model_name(model);
  j["parametrisation"] = bike.parametrisation;
  j["convention"] = "benchmark: q = [lean phi, steer delta] as in Meijaard et al. 2007";
}

int cmd_eig(int argc, char** argv) {
  std::set<std::string> opts = kBikeOptions;
  opts.insert("--speed");
  const Args a(argc, argv, opts, {"--json"});
  const Bike bike = resolve_bike(a.get("--bike"));
  const double v = a.number("--speed");
  check_speed(v, "--speed");
  const Model model = model_of(a, bike);
  const auto r = eigen_at(linearise(bike, model), v);
  if (a.flag("--json")) {
    json j = to_json(r);
    tag(j, bike, model);
    print_json(j);
    return 0;
  }
  std::cout << bike.name << " at v = " << format_number(v) << " m/s (" << model_name(model)
            << ", benchmark convention): " << (r.stable ? "stable" : "unstable") << "\n";
  std::cout << "  mode           re [1/s]        im [1/s]    |lean|  |steer|\n";
  for (const auto& e : r.modes) {
    std::string name(mode_name(e.mode));
    name.resize(13, ' ');
    std::cout << "  " << name << fmt("%14.8f", e.s.real()) << "  " << fmt("%14.8f", e.s.imag()) << "  "
              << fmt("%7.4f", std::abs(e.lean)) << "  " << fmt("%7.4f", std::abs(e.steer)) << "\n";
  }
  return 0;
}

int cmd_band(int argc, char** argv) {
  const Args a(argc, argv, kBikeOptions, {"--json"});
  const Bike bike = resolve_bike(a.get("--bike"));
  const Model model = model_of(a, bike);
  const Band band = stability_band(linearise(bike, model));
  std::optional<Sensitivities> sens;
  if (bike.parametrisation == "benchmark") sens = band_sensitivities(bike.params, band);
  if (a.flag("--json")) {
    json j = to_json(band, sens ? &*sens : nullptr);
    tag(j, bike, model);
    print_json(j);
    return 0;
  }
  auto speed = [](const std::optional<double>& x) { return x ? fmt("%.10f", *x) + " m/s" : std::string("none"); };
  std::cout << bike.name << " (" << model_name(model) << "): " << describe(band) << "\n";
  std::cout << "  weave speed        " << speed(band.weave_speed) << "\n";
  std::cout << "  capsize speed      " << speed(band.capsize_speed) << "\n";
  std::cout << "  weave pair born at " << speed(band.weave_birth_speed) << "\n";
  for (const auto& c : band.crossings)
    std::cout << "  at " << fmt("%.10f", c.speed) << " m/s the " << mode_name(c.mode) << " mode becomes "
              << (c.becomes_stable ? "stable" : "unstable") << "\n";
  if (sens && (sens->weave_speed || sens->capsize_speed)) {
    std::cout << "  sensitivities [m/s per unit]   d(weave speed)   d(capsize speed)\n";
    for (std::size_t i = 0; i < Params::kCount; ++i) {
      std::string n(kParamNames[i]);
      n.resize(6, ' ');
      std::cout << "    " << n << "                     "
                << (sens->weave_speed ? fmt("%14.6g", (*sens->weave_speed)[i]) : std::string(14, ' ')) << "   "
                << (sens->capsize_speed ? fmt("%14.6g", (*sens->capsize_speed)[i]) : std::string()) << "\n";
    }
  }
  return 0;
}

int cmd_sweep(int argc, char** argv) {
  std::set<std::string> opts = kBikeOptions;
  opts.insert({"--from", "--to", "--step"});
  const Args a(argc, argv, opts, {"--json", "--csv"});
  const Bike bike = resolve_bike(a.get("--bike"));
  const double from = a.number("--from"), to = a.number("--to"), step = a.number("--step");
  check_speed(from, "--from");
  check_speed(to, "--to");
  if (!(step > 0)) throw ValidationError({{"--step", format_number(step), "must be > 0"}});
  if (to < from) throw ValidationError({{"--to", format_number(to), "must be >= --from"}});
  const auto speeds = speed_range(from, to, step);
  if (speeds.size() > 100000)
    throw ValidationError({{"--step", format_number(step), "at most 100000 speeds per sweep"}});
  const Model model = model_of(a, bike);
  const Sweep s = sweep(linearise(bike, model), speeds);
  if (a.flag("--json")) {
    json j = to_json(s);
    tag(j, bike, model);
    print_json(j);
    return 0;
  }
  // CSV and text: one row per speed, re and im of each mode curve.
  const bool csv = a.flag("--csv");
  const char* sep = csv ? "," : "\t";
  std::cout << "speed";
  for (const auto& c : s.curves) {
    const std::string n = std::string(mode_name(c.mode)) + (c.branch ? std::to_string(c.branch + 1) : "");
    std::cout << sep << n << "_re" << sep << n << "_im";
  }
  std::cout << sep << "stable\n";
  for (std::size_t k = 0; k < s.speeds.size(); ++k) {
    std::cout << format_number(s.speeds[k]);
    for (const auto& c : s.curves) {
      auto cell = [&](double x) { return std::isfinite(x) ? format_number(x) : std::string(); };
      std::cout << sep << cell(c.re[k]) << sep << cell(c.im[k]);
    }
    std::cout << sep << (s.stable[k] ? "true" : "false") << "\n";
  }
  return 0;
}

int cmd_matrices(int argc, char** argv) {
  const Args a(argc, argv, kBikeOptions, {"--json"});
  const Bike bike = resolve_bike(a.get("--bike"));
  const Model model = model_of(a, bike);
  const Canonical m = linearise(bike, model);
  if (a.flag("--json")) {
    json j = to_json(m);
    const std::string equation = j["convention"];
    tag(j, bike, model);
    j["convention"] = "benchmark: " + equation;
    print_json(j);
    return 0;
  }
  auto show = [](const char* name, const Mat2<double>& A) {
    std::cout << "  " << name << " = [" << fmt("%.15g", A(0, 0)) << ", " << fmt("%.15g", A(0, 1)) << "; "
              << fmt("%.15g", A(1, 0)) << ", " << fmt("%.15g", A(1, 1)) << "]\n";
  };
  std::cout << bike.name << " (" << model_name(model) << "), q = [lean, steer], benchmark convention\n";
  show("M ", m.M);
  show("C1", m.C1);
  show("K0", m.K0);
  show("K2", m.K2);
  std::cout << "  g  = " << format_number(m.g) << "\n";
  return 0;
}


}  // namespace

BIKESTAB_COMMAND(presets, "presets [--json]", cmd_presets);
BIKESTAB_COMMAND(eig, "eig --bike BIKE --speed V [--model M] [--json]", cmd_eig);
BIKESTAB_COMMAND(band, "band --bike BIKE [--model M] [--json]", cmd_band);
BIKESTAB_COMMAND(sweep, "sweep --bike BIKE --from A --to B --step S [--model M] [--json | --csv]", cmd_sweep);
BIKESTAB_COMMAND(matrices, "matrices --bike BIKE [--model M] [--json]", cmd_matrices);

}  // namespace bikestab::cli
