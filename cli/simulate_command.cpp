// Simulation subcommands (docs/SIMULATION.md):
//   bikestab simulate --bike B --speed V [--roll-rate R ...] [--duration T] [--json|--csv]
//   bikestab accelerations --bike B --speed V [--roll R --steer S --roll-rate ...] [--json]
//   bikestab fit-eigenvalues FILE.csv [--order 4] [--bike B] [--json]
// The flags become the JSON fields of the API body and go through the same readers
// (core/simulation_input.h), so the rules and limits are the API's; --json prints the bytes the
// API answers.
#include <initializer_list>
#include <iostream>
#include <map>
#include <memory>
#include <utility>

#include "cli/command.h"
#include "core/input.h"
#include "core/pipeline.h"

namespace bikestab::cli {
namespace {

using nlohmann::json;

// A number flag that may be absent: the option, and where its value lands.
struct NumberFlag {
  double value = 0;
  CLI::Option* option = nullptr;
  bool given() const { return option && option->count() > 0; }
};

struct StateFlags {
  NumberFlag roll, steer, roll_rate, steer_rate;
  bool constant_speed = false;
};

void add_state_flags(CLI::App& cmd, StateFlags& s) {
  s.roll.option = cmd.add_option("--roll", s.roll.value, "initial roll phi [rad] (benchmark convention)");
  s.steer.option = cmd.add_option("--steer", s.steer.value, "initial steer delta [rad]");
  s.roll_rate.option = cmd.add_option("--roll-rate", s.roll_rate.value, "initial roll rate [rad/s]");
  s.steer_rate.option = cmd.add_option("--steer-rate", s.steer_rate.value, "initial steer rate [rad/s]");
  cmd.add_flag("--constant-speed", s.constant_speed, "rear wheel driven at constant spin (default: free rolling)");
}

// Sets j[name] to each given flag's value; absent flags stay absent (the reader's defaults apply).
void put_given(json& j, std::initializer_list<std::pair<const char*, const NumberFlag*>> flags) {
  for (const auto& [name, flag] : flags)
    if (flag->given()) j[name] = flag->value;
}

json state_json(const StateFlags& s, double speed) {
  json j = {{"speed", speed}, {"setting", s.constant_speed ? "constant-speed" : "free-rolling"}};
  json initial = json::object();
  put_given(initial, {{"roll", &s.roll}, {"steer", &s.steer}, {"roll_rate", &s.roll_rate}, {"steer_rate", &s.steer_rate}});
  j["initial"] = initial;
  return j;
}

// ---- simulate ----

struct SimulateOptions {
  DesignFlags design;
  double speed = 0;
  StateFlags state;
  NumberFlag duration, interval, tolerance, roll_limit;
  NumberFlag steer_torque, lateral_force, push_start, push_length;
  bool no_linear = false;
  OutputFlags out;
};

json push_profile(const SimulateOptions& o, double magnitude) {
  json p = {{"magnitude", magnitude}};
  if (o.push_length.given()) {
    p["shape"] = "pulse";
    p["start"] = o.push_start.given() ? o.push_start.value : 0.0;
    p["length"] = o.push_length.value;
  } else if (o.push_start.given()) {
    p["shape"] = "step";
    p["start"] = o.push_start.value;
  } else {
    p["shape"] = "constant";
  }
  return p;
}

int simulate_command(const SimulateOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  json j = state_json(o.state, o.speed);
  put_given(j, {{"duration", &o.duration}, {"interval", &o.interval}, {"tolerance", &o.tolerance},
               {"roll_limit", &o.roll_limit}});
  if (o.no_linear) j["linear"] = false;
  json push = json::object();
  if (o.steer_torque.given()) push["steer_torque"] = push_profile(o, o.steer_torque.value);
  if (o.lateral_force.given()) push["lateral_force"] = push_profile(o, o.lateral_force.value);
  if (!push.empty()) j["push"] = push;
  const auto request = read_simulation(j, "", errors);
  errors.throw_if_any();
  Workspace ws;
  const bool long_run = request->duration >= 10 && !o.out.json && !o.out.csv;
  if (long_run) std::cerr << "simulating " << format_number(request->duration) << " s ...\n";
  if (o.out.json) {
    print_json(simulation_json(*design, *request, ws));
    return 0;
  }
  const simulation::Result r = analyse_simulation(*design, *request, ws);
  const bool lin = !r.linear.empty();
  const char* sep = o.out.csv ? "," : "\t";
  std::cout << "t" << sep << "roll" << sep << "steer" << sep << "roll_rate" << sep << "steer_rate" << sep << "pitch"
            << sep << "yaw" << sep << "x" << sep << "y" << sep << "x_front" << sep << "y_front" << sep << "speed" << sep
            << "energy";
  if (lin) std::cout << sep << "linear_roll" << sep << "linear_steer";
  std::cout << "\n";
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const auto& s = r.samples[i];
    std::cout << format_number(s.t);
    for (double x : {s.roll, s.steer, s.roll_rate, s.steer_rate, s.pitch, s.yaw, s.x, s.y, s.xf, s.yf, s.speed, s.energy})
      std::cout << sep << format_number(x);
    if (lin) std::cout << sep << format_number(r.linear[i].roll) << sep << format_number(r.linear[i].steer);
    std::cout << "\n";
  }
  if (r.fell)
    std::cerr << "fell at t = " << format_number(*r.fall_time) << " s (" << r.fall_reason << ")\n";
  if (r.stopped) std::cerr << "stopped: the evaluation budget ran out before the duration\n";
  if (long_run) std::cerr << "done: " << r.rhs_evaluations << " evaluations, " << r.steps << " steps\n";
  return 0;
}

// ---- accelerations ----

struct AccelerationsOptions {
  DesignFlags design;
  double speed = 0;
  StateFlags state;
  NumberFlag steer_torque;
  OutputFlags out;
};

int accelerations_command(const AccelerationsOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  json j = state_json(o.state, o.speed);
  put_given(j, {{"steer_torque", &o.steer_torque}});
  const auto request = read_accelerations(j, "", errors);
  errors.throw_if_any();
  if (o.out.json) {
    print_json(accelerations_json(*design, *request));
    return 0;
  }
  const simulation::Accelerations a = analyse_accelerations(*design, *request);
  std::cout << "benchmark convention, " << (o.state.constant_speed ? "constant speed" : "free rolling") << "\n";
  std::cout << "  roll acceleration   " << fmt("%.13g", a.roll_acc) << " rad/s^2\n";
  std::cout << "  steer acceleration  " << fmt("%.13g", a.steer_acc) << " rad/s^2\n";
  std::cout << "  speed acceleration  " << fmt("%.13g", a.speed_acc) << " m/s^2 (rear spin " << fmt("%.13g", a.spin_acc)
            << " rad/s^2)\n";
  std::cout << "  pitch               " << fmt("%.13g", a.pitch) << " rad from upright\n";
  std::cout << "  pitch rate          " << fmt("%.13g", a.pitch_rate) << " rad/s\n";
  std::cout << "  yaw rate            " << fmt("%.13g", a.yaw_rate) << " rad/s\n";
  std::cout << "  front spin rate     " << fmt("%.13g", a.front_spin_rate) << " rad/s\n";
  if (o.state.constant_speed) std::cout << "  drive torque        " << fmt("%.13g", a.drive_torque) << " N m\n";
  return 0;
}

// ---- fit-eigenvalues ----

struct FitOptions {
  std::string file;
  int order = 4;
  DesignFlags design;  // optional here
  OutputFlags out;
};

int fit_command(const FitOptions& o) {
  FieldErrors errors;
  const auto text = read_input_file(o.file, errors);
  std::optional<TimeSeries> ts;
  if (text) ts = read_time_series_csv(*text, o.file, errors);
  if (o.order < 1 || o.order > 8) errors.add("--order", std::to_string(o.order), "must be within [1, 8]");
  std::optional<Design> design;
  if (!o.design.bike.empty()) design = read_design_flags(o.design, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(fit_json(*ts, o.order, design ? &*design : nullptr, ws));
    return 0;
  }
  const simulation::FitResult f = analyse_fit(*ts, o.order);
  std::cout << "eigenvalues fitted to " << f.samples << " samples (95 % intervals)\n";
  for (std::size_t k = 0; k < f.eigenvalues.size(); ++k) {
    const auto& e = f.eigenvalues[k];
    std::cout << "  " << (static_cast<int>(k) == f.weave ? "weave  " : (e.oscillatory ? "pair   " : "real   "))
              << fmt("%12.6f", e.s.real()) << " +- " << fmt("%.3g", e.re_halfwidth);
    if (e.oscillatory) std::cout << "  +-i " << fmt("%10.6f", e.s.imag()) << " +- " << fmt("%.3g", e.im_halfwidth);
    std::cout << "\n";
  }
  std::cout << "  relative residual " << fmt("%.3g", f.rms_residual) << "\n";
  return 0;
}

void add_simulation_commands(CLI::App& app) {
  {
    auto o = std::make_shared<SimulateOptions>();
    CLI::App* cmd = add_command(app, "simulate", "nonlinear time simulation, beside the linear model's response",
                                [o] { return simulate_command(*o); });
    add_design_flags(*cmd, o->design);
    cmd->add_option("--speed", o->speed, "initial forward speed [m/s]")->required()->type_name("V");
    add_state_flags(*cmd, o->state);
    o->duration.option = cmd->add_option("--duration", o->duration.value, "seconds to simulate (default 5)");
    o->interval.option = cmd->add_option("--interval", o->interval.value, "seconds between samples (default 0.01)");
    o->tolerance.option = cmd->add_option("--tolerance", o->tolerance.value, "error per step (default 1e-10)");
    o->roll_limit.option = cmd->add_option("--roll-limit", o->roll_limit.value, "|roll| of a fall [rad] (default 1.2)");
    o->steer_torque.option = cmd->add_option("--steer-torque", o->steer_torque.value, "push: steer torque [N m]");
    o->lateral_force.option =
        cmd->add_option("--lateral-force", o->lateral_force.value, "push: lateral force at the rear frame mass centre [N]");
    o->push_start.option = cmd->add_option("--push-start", o->push_start.value, "push: start [s] (a step without --push-length)");
    o->push_length.option = cmd->add_option("--push-length", o->push_length.value, "push: a pulse of this length [s]");
    cmd->add_flag("--no-linear", o->no_linear, "without the linear model's response");
    add_output_flags(*cmd, o->out, true);
  }
  {
    auto o = std::make_shared<AccelerationsOptions>();
    CLI::App* cmd = add_command(app, "accelerations", "roll, steer and speed accelerations at a state (nonlinear)",
                                [o] { return accelerations_command(*o); });
    add_design_flags(*cmd, o->design, false);
    cmd->add_option("--speed", o->speed, "forward speed [m/s]")->required()->type_name("V");
    add_state_flags(*cmd, o->state);
    o->steer_torque.option = cmd->add_option("--steer-torque", o->steer_torque.value, "steer torque [N m]");
    add_output_flags(*cmd, o->out, false);
  }
  {
    auto o = std::make_shared<FitOptions>();
    CLI::App* cmd = add_command(app, "fit-eigenvalues", "eigenvalues fitted to a time series (CSV), with 95 % intervals",
                                [o] { return fit_command(*o); });
    cmd->add_option("file", o->file, "CSV: time and channels (roll_rate, steer, ...), optional speed")->required();
    cmd->add_option("--order", o->order, "number of eigenvalues (default 4)");
    cmd->add_option("--bike", o->design.bike, "the model's eigenvalues at the series' mean speed beside the fit");
    o->design.model_option = cmd->add_option("--model", o->design.model, "closed-form or multibody");
    add_output_flags(*cmd, o->out, false);
  }
}
BIKESTAB_COMMANDS(add_simulation_commands);

}  // namespace
}  // namespace bikestab::cli
