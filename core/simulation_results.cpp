// The simulation results of the pipeline (core/pipeline.h): the nonlinear simulation, the
// accelerations at a state and the eigenvalue fit, with their JSON forms.
#include <cmath>
#include <stdexcept>

#include "core/input.h"
#include "core/json_writer.h"
#include "core/modes.h"
#include "core/multibody/convert.h"
#include "core/pipeline.h"

namespace bikestab {

namespace {

namespace sim = simulation;

multibody::Whipple whipple_of(const Design& d) {
  if (const Params* p = d.bicycle.benchmark()) return multibody::model_from_benchmark(*p);
  return multibody::model_from_sevilla(std::get<multibody::SevillaParams>(d.bicycle.params));
}

std::string_view setting_name(sim::Setting s) {
  return s == sim::Setting::free_rolling ? "free-rolling" : "constant-speed";
}

[[noreturn]] void no_contact(const std::string& field, double roll, double steer) {
  throw ValidationError({{field, "{\"roll\":" + std::to_string(roll) + ",\"steer\":" + std::to_string(steer) + "}",
                          "no pitch puts the front wheel on the ground at this roll and steer"}});
}

template <class Get>
void column(JsonWriter& w, std::string_view name, const std::vector<sim::Sample>& s, Get get) {
  w.key(name).begin_array();
  for (const auto& x : s) w.number(get(x));
  w.end_array();
}

template <class Get>
void lcolumn(JsonWriter& w, std::string_view name, const std::vector<sim::LinearSample>& s, Get get) {
  w.key(name).begin_array();
  for (const auto& x : s) w.number(get(x));
  w.end_array();
}


}  // namespace

sim::Result analyse_simulation(const Design& d, const sim::Request& r, Workspace& ws) {
  const multibody::Whipple m = whipple_of(d);
  const Canonical lin = linearise(d, ws);
  try {
    return sim::simulate(m, r, r.linear ? &lin : nullptr);
  } catch (const std::domain_error&) {
    no_contact("initial", r.initial.roll, r.initial.steer);
  }
}

std::string simulation_json(const Design& d, const sim::Request& r, Workspace& ws) {
  const sim::Result res = analyse_simulation(d, r, ws);
  std::string out;
  out.reserve(256 + res.samples.size() * 13 * 22);
  JsonWriter w(out);
  w.begin_object();
  w.key("convention").string("benchmark");
  w.key("duration").number(r.duration);
  w.key("evaluations").integer(res.rhs_evaluations);
  w.key("fall");
  if (res.fell) {
    w.begin_object();
    w.key("reason").string(res.fall_reason);
    w.key("time").number(res.fall_time.value_or(0.0));
    w.end_object();
  } else {
    w.null();
  }
  w.key("interval").number(r.interval);
  w.key("linear");
  if (!res.linear.empty()) {
    w.begin_object();
    w.key("model").string(model_name(d.model));
    lcolumn(w, "roll", res.linear, [](const auto& x) { return x.roll; });
    lcolumn(w, "roll_rate", res.linear, [](const auto& x) { return x.roll_rate; });
    lcolumn(w, "steer", res.linear, [](const auto& x) { return x.steer; });
    lcolumn(w, "steer_rate", res.linear, [](const auto& x) { return x.steer_rate; });
    w.end_object();
  } else {
    w.null();
  }
  w.key("model").string("multibody");
  w.key("parametrisation").string(parametrisation_name(d.bicycle.parametrisation()));
  w.key("samples").begin_object();
  column(w, "energy", res.samples, [](const auto& x) { return x.energy; });
  column(w, "pitch", res.samples, [](const auto& x) { return x.pitch; });
  column(w, "roll", res.samples, [](const auto& x) { return x.roll; });
  column(w, "roll_rate", res.samples, [](const auto& x) { return x.roll_rate; });
  column(w, "speed", res.samples, [](const auto& x) { return x.speed; });
  column(w, "steer", res.samples, [](const auto& x) { return x.steer; });
  column(w, "steer_rate", res.samples, [](const auto& x) { return x.steer_rate; });
  column(w, "t", res.samples, [](const auto& x) { return x.t; });
  column(w, "x", res.samples, [](const auto& x) { return x.x; });
  column(w, "x_front", res.samples, [](const auto& x) { return x.xf; });
  column(w, "y", res.samples, [](const auto& x) { return x.y; });
  column(w, "y_front", res.samples, [](const auto& x) { return x.yf; });
  column(w, "yaw", res.samples, [](const auto& x) { return x.yaw; });
  w.end_object();
  w.key("setting").string(setting_name(r.setting));
  w.key("steps").integer(res.steps);
  w.key("stopped").boolean(res.stopped);
  w.key("tolerance").number(r.tolerance);
  w.end_object();
  return out;
}

sim::Accelerations analyse_accelerations(const Design& d, const AccelerationsRequest& a) {
  try {
    return sim::accelerations(whipple_of(d), a.state, a.setting, a.steer_torque);
  } catch (const std::domain_error&) {
    no_contact("initial", a.state.roll, a.state.steer);
  }
}

std::string accelerations_json(const Design& d, const AccelerationsRequest& a) {
  const sim::Accelerations x = analyse_accelerations(d, a);
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("accelerations").begin_object();
  w.key("roll").number(x.roll_acc);
  w.key("speed").number(x.speed_acc);
  w.key("spin").number(x.spin_acc);
  w.key("steer").number(x.steer_acc);
  w.end_object();
  w.key("convention").string("benchmark");
  w.key("drive_torque").number(x.drive_torque);
  w.key("energy").number(x.energy);
  w.key("model").string("multibody");
  w.key("parametrisation").string(parametrisation_name(d.bicycle.parametrisation()));
  w.key("pitch").number(x.pitch);
  w.key("rates").begin_object();
  w.key("front_spin").number(x.front_spin_rate);
  w.key("pitch").number(x.pitch_rate);
  w.key("x").number(x.x_rate);
  w.key("y").number(x.y_rate);
  w.key("yaw").number(x.yaw_rate);
  w.end_object();
  w.key("setting").string(setting_name(a.setting));
  w.end_object();
  return out;
}

sim::FitResult analyse_fit(const TimeSeries& ts, int order) {
  sim::FitInput in = ts.fit;
  in.order = order;
  try {
    return sim::fit_eigenvalues(in);
  } catch (const std::invalid_argument& e) {
    throw ValidationError({{"csv", std::to_string(in.t.size()) + " rows", e.what()}});
  }
}

std::string fit_json(const TimeSeries& ts, int order, const Design* d, Workspace& ws) {
  const sim::FitResult f = analyse_fit(ts, order);
  std::string out;
  JsonWriter w(out);
  auto eig = [&](const sim::FittedEigenvalue& e) {
    w.begin_object();
    w.key("im").number(e.s.imag());
    w.key("im_ci95").number(e.im_halfwidth);
    w.key("oscillatory").boolean(e.oscillatory);
    w.key("re").number(e.s.real());
    w.key("re_ci95").number(e.re_halfwidth);
    w.end_object();
  };
  std::optional<double> mean, sd;
  if (!ts.speed.empty()) {
    double s = 0, s2 = 0;
    for (double v : ts.speed) s += v;
    mean = s / static_cast<double>(ts.speed.size());
    for (double v : ts.speed) s2 += (v - *mean) * (v - *mean);
    sd = std::sqrt(s2 / static_cast<double>(ts.speed.size()));
  }
  w.begin_object();
  w.key("channels").begin_array();
  for (const auto& c : ts.channel_names) w.string(c);
  w.end_array();
  w.key("eigenvalues").begin_array();
  for (const auto& e : f.eigenvalues) eig(e);
  w.end_array();
  w.key("iterations").integer(f.iterations);
  w.key("model");
  if (d && mean && *mean <= limits::kMaxSpeed && *mean >= 0) {
    const EigenResult r = analyse_eigenvalues(*d, *mean, ws);
    w.begin_object();
    w.key("eigenvalues").begin_array();
    for (const auto& e : r.modes) {
      w.begin_object();
      w.key("im").number(e.s.imag());
      w.key("mode").string(mode_name(e.mode));
      w.key("re").number(e.s.real());
      w.end_object();
    }
    w.end_array();
    w.key("model").string(model_name(d->model));
    w.key("speed").number(*mean);
    w.end_object();
  } else {
    w.null();
  }
  w.key("order").integer(order);
  w.key("rms_residual").number(f.rms_residual);
  w.key("samples").integer(f.samples);
  w.key("speed");
  if (mean) {
    w.begin_object();
    w.key("mean").number(*mean);
    w.key("std").number(*sd);
    w.end_object();
  } else {
    w.null();
  }
  w.key("weave");
  if (f.weave >= 0)
    eig(f.eigenvalues[static_cast<std::size_t>(f.weave)]);
  else
    w.null();
  w.end_object();
  return out;
}

}  // namespace bikestab
