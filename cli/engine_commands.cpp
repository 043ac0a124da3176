// Engine subcommands: presets, eig, band, sweep, matrices. Their --json is the pipeline's
// serialised result (core/pipeline.h), the bytes the HTTP API answers; the text and CSV tables
// are drawn from the typed results of the same pipeline.
#include <cmath>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

// ---- presets ----

int presets_command(const OutputFlags& out) {
  if (out.json) {
    json list = json::array();
    for (const auto& p : presets())
      list.push_back({{"name", p.name},
                      {"description", p.description},
                      {"parametrisation", parametrisation_name(p.bicycle.parametrisation())}});
    print_json(list);
    return 0;
  }
  if (out.csv) std::cout << "name,parametrisation,description\n";
  for (const auto& p : presets()) {
    const std::string_view kind = parametrisation_name(p.bicycle.parametrisation());
    if (out.csv) {
      std::cout << csv_cell(p.name) << "," << kind << "," << csv_cell(p.description) << "\n";
    } else {
      std::cout << p.name << "\t" << kind << "\t" << p.description << "\n";
    }
  }
  return 0;
}

// ---- eig ----

struct EigOptions {
  DesignFlags design;
  double speed = 0;
  OutputFlags out;
};

int eig_command(const EigOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  const auto v = read_speed_flag(o.speed, "--speed", errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(eigenvalues_json(*design, *v, ws));
    return 0;
  }
  const EigenResult r = analyse_eigenvalues(*design, *v, ws);
  if (o.out.csv) {
    std::cout << "mode,re,im,abs_lean,abs_steer\n";
    for (const auto& e : r.modes)
      std::cout << mode_name(e.mode) << "," << format_number(e.s.real()) << "," << format_number(e.s.imag()) << ","
                << format_number(std::abs(e.lean)) << "," << format_number(std::abs(e.steer)) << "\n";
    return 0;
  }
  std::cout << terminal_text(design->bicycle.name) << " at v = " << format_number(*v) << " m/s ("
            << model_name(design->model) << ", benchmark convention): " << (r.stable ? "stable" : "unstable") << "\n";
  std::cout << "  mode           re [1/s]        im [1/s]    |lean|  |steer|\n";
  for (const auto& e : r.modes) {
    std::string name(mode_name(e.mode));
    name.resize(13, ' ');
    std::cout << "  " << name << fmt("%14.8f", e.s.real()) << "  " << fmt("%14.8f", e.s.imag()) << "  "
              << fmt("%7.4f", std::abs(e.lean)) << "  " << fmt("%7.4f", std::abs(e.steer)) << "\n";
  }
  return 0;
}

// ---- band ----

struct BandOptions {
  DesignFlags design;
  OutputFlags out;
  std::string uncertainty;  // "", "first-order", "monte-carlo"
  int samples = 10000;
  long long seed = 1;
};

// --uncertainty/--samples/--seed through the API's reader, so the rules are the same.
std::optional<UncertaintyOptions> read_uncertainty_flags(const BandOptions& o, FieldErrors& errors) {
  if (o.uncertainty.empty()) return std::nullopt;
  FieldErrors flag_errors;
  auto u = read_uncertainty_options(json{{"method", o.uncertainty}, {"samples", o.samples}, {"seed", o.seed}}, "",
                                    flag_errors);
  if (!flag_errors.empty()) {
    try {
      flag_errors.throw_if_any();
    } catch (const ValidationError& e) {
      for (const FieldError& err : e.errors()) errors.add("--" + (err.field == "method" ? std::string("uncertainty") : err.field), err.value, err.message);
    }
  }
  return u;
}

// The CSV of a band: a column per critical speed, its value in the first row and its derivative
// with respect to each benchmark parameter in the rows below (benchmark bicycles only); a speed
// that does not exist, or a derivative not available, is an empty cell.
void print_band_csv(const BandResult& r) {
  auto cell = [](const std::optional<double>& x) { return x ? format_number(*x) : std::string(); };
  std::cout << "quantity,weave_speed,capsize_speed\n";
  std::cout << "speed," << cell(r.band.weave_speed) << "," << cell(r.band.capsize_speed) << "\n";
  if (!r.sensitivities) return;
  const Sensitivities& s = *r.sensitivities;
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    auto d = [&](const std::optional<Gradient>& g) { return g ? format_number((*g)[i]) : std::string(); };
    std::cout << "d/d" << kParamNames[i] << "," << d(s.weave_speed) << "," << d(s.capsize_speed) << "\n";
  }
}

int band_command(const BandOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  const auto uncertainty = read_uncertainty_flags(o, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(band_json(*design, uncertainty, ws, "--uncertainty"));
    return 0;
  }
  const BandWithUncertainty ru = analyse_band_uncertainty(*design, uncertainty, ws, "--uncertainty");
  const BandResult& r = ru.band;
  if (o.out.csv) {
    print_band_csv(r);
    return 0;
  }
  const Band& band = r.band;
  auto speed = [](const std::optional<double>& x) { return x ? fmt("%.10f", *x) + " m/s" : std::string("none"); };
  std::cout << terminal_text(design->bicycle.name) << " (" << model_name(design->model) << "): " << describe(band)
            << "\n";
  std::cout << "  weave speed        " << speed(band.weave_speed) << "\n";
  std::cout << "  capsize speed      " << speed(band.capsize_speed) << "\n";
  std::cout << "  weave pair born at " << speed(band.weave_birth_speed) << "\n";
  if (const auto& u = ru.uncertainty) {
    const bool mc = u->options.method == UncertaintyMethod::monte_carlo;
    auto line = [&](const char* what, const std::optional<SpeedSpread>& x) {
      std::cout << "  " << what;
      if (!x) {
        std::cout << "none\n";
        return;
      }
      std::cout << fmt("%.6f", x->value) << " +/- " << fmt("%.6f", x->std) << " m/s";
      if (mc)
        std::cout << " (mean; 2.5/50/97.5%: " << fmt("%.6f", *x->p2_5) << " " << fmt("%.6f", *x->p50) << " "
                  << fmt("%.6f", *x->p97_5) << ", " << x->samples << " samples)";
      std::cout << "\n";
    };
    std::cout << "  uncertainty (" << (mc ? "monte-carlo" : "first-order") << ")"
              << (mc ? ", " + std::to_string(u->skipped) + " samples skipped (a broken physical rule)" : "") << "\n";
    line("  weave speed      ", u->weave_speed);
    line("  capsize speed    ", u->capsize_speed);
  }
  for (const auto& c : band.crossings)
    std::cout << "  at " << fmt("%.10f", c.speed) << " m/s the " << mode_name(c.mode) << " mode becomes "
              << (c.becomes_stable ? "stable" : "unstable") << "\n";
  const auto& sens = r.sensitivities;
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

// ---- sweep ----

struct SweepOptions {
  DesignFlags design;
  double from = 0, to = 0, step = 0;
  OutputFlags out;
};

int sweep_command(const SweepOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  const auto speeds = speed_grid(o.from, o.to, o.step, GridFields{"--from", "--to", "--step"}, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(sweep_json(*design, *speeds, ws));
    return 0;
  }
  const Sweep s = analyse_sweep(*design, *speeds, ws);
  // CSV and text: one row per speed, re and im of each mode curve.
  const char* sep = o.out.csv ? "," : "\t";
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

// ---- matrices ----

struct MatricesOptions {
  DesignFlags design;
  OutputFlags out;
};

int matrices_command(const MatricesOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(matrices_json(*design, ws));
    return 0;
  }
  const Canonical m = linearise(*design, ws);
  if (o.out.csv) {
    std::cout << "matrix,a11,a12,a21,a22\n";
    for (auto [name, A] : {std::pair{"M", &m.M}, {"C1", &m.C1}, {"K0", &m.K0}, {"K2", &m.K2}})
      std::cout << name << "," << format_number((*A)(0, 0)) << "," << format_number((*A)(0, 1)) << ","
                << format_number((*A)(1, 0)) << "," << format_number((*A)(1, 1)) << "\n";
    std::cout << "g," << format_number(m.g) << ",,,\n";
    return 0;
  }
  auto show = [](const char* name, const Mat2<double>& A) {
    std::cout << "  " << name << " = [" << fmt("%.15g", A(0, 0)) << ", " << fmt("%.15g", A(0, 1)) << "; "
              << fmt("%.15g", A(1, 0)) << ", " << fmt("%.15g", A(1, 1)) << "]\n";
  };
  std::cout << terminal_text(design->bicycle.name) << " (" << model_name(design->model)
            << "), q = [lean, steer], benchmark convention\n";
  show("M ", m.M);
  show("C1", m.C1);
  show("K0", m.K0);
  show("K2", m.K2);
  std::cout << "  g  = " << format_number(m.g) << "\n";
  return 0;
}

// ---- Registration ----

void add_engine_commands(CLI::App& app) {
  {
    auto o = std::make_shared<OutputFlags>();
    CLI::App* cmd = add_command(app, "presets", "list the bicycles shipped with bikestab (the BIKE names)",
                                [o] { return presets_command(*o); });
    add_output_flags(*cmd, *o, true);
  }
  {
    auto o = std::make_shared<EigOptions>();
    CLI::App* cmd = add_command(app, "eig", "eigenvalues and modes at one speed", [o] { return eig_command(*o); });
    add_design_flags(*cmd, o->design);
    cmd->add_option("--speed", o->speed, "forward speed [m/s]")->required()->type_name("V");
    add_output_flags(*cmd, o->out, true);
  }
  {
    auto o = std::make_shared<BandOptions>();
    CLI::App* cmd = add_command(app, "band", "the speeds at which the bicycle is self-stable, and their sensitivities",
                                [o] { return band_command(*o); });
    add_design_flags(*cmd, o->design);
    add_output_flags(*cmd, o->out, true);
    cmd->add_option("--uncertainty", o->uncertainty,
                    "how sure the band is, from the bicycle's standard deviations: first-order or monte-carlo "
                    "(first-order by default when the bicycle file gives them)")
        ->type_name("METHOD");
    cmd->add_option("--samples", o->samples, "monte-carlo samples (default 10000)")->type_name("N");
    cmd->add_option("--seed", o->seed, "monte-carlo seed (default 1)")->type_name("S");
    cmd->footer(
        cmd->get_footer() + "\n" +
        "--csv: a column per critical speed (weave_speed, capsize_speed); the row `speed` holds the speeds, the rows\n"
        "`d/dw` ... `d/dIFyy` their derivatives [m/s per unit] (benchmark bicycles only); empty: none.");
  }
  {
    auto o = std::make_shared<SweepOptions>();
    CLI::App* cmd = add_command(app, "sweep", "eigenvalues over a range of speeds, one row per speed",
                                [o] { return sweep_command(*o); });
    add_design_flags(*cmd, o->design);
    cmd->add_option("--from", o->from, "first speed [m/s]")->required()->type_name("A");
    cmd->add_option("--to", o->to, "last speed [m/s]")->required()->type_name("B");
    cmd->add_option("--step", o->step, "speed step [m/s]")->required()->type_name("S");
    add_output_flags(*cmd, o->out, true);
  }
  {
    auto o = std::make_shared<MatricesOptions>();
    CLI::App* cmd = add_command(app, "matrices", "the linearised equations of motion: M, C1, K0, K2 and g",
                                [o] { return matrices_command(*o); });
    add_design_flags(*cmd, o->design);
    add_output_flags(*cmd, o->out, true);
  }
}

}  // namespace

BIKESTAB_COMMANDS(add_engine_commands);

}  // namespace bikestab::cli
