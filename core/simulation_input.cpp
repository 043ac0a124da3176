#include "core/simulation_input.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/input.h"
#include "core/limits.h"

namespace bikestab {

namespace {

using nlohmann::json;
namespace sim = simulation;

std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// A number in [lo, hi] (finite); nullopt with an error otherwise.
std::optional<double> read_range(const json& j, const std::string& key, const std::string& path, double lo, double hi,
                                 const std::string& rule, FieldErrors& errors) {
  const std::string f = field_path(path, key);
  const auto x = read_number(j[key], f, errors);
  if (!x) return std::nullopt;
  if (!(*x >= lo && *x <= hi)) {
    errors.add(f, num(*x), rule);
    return std::nullopt;
  }
  return x;
}

std::optional<sim::Setting> read_setting(const json& v, const std::string& path, FieldErrors& errors) {
  const auto s = read_string(v, path, 32, errors);
  if (!s) return std::nullopt;
  if (*s == "free-rolling") return sim::Setting::free_rolling;
  if (*s == "constant-speed") return sim::Setting::constant_speed;
  errors.add(path, json_text(v), "must be \"free-rolling\" or \"constant-speed\"");
  return std::nullopt;
}

// "initial": roll, steer and their rates.
void read_initial(const json& j, const std::string& path, double roll_limit, sim::Initial& x, FieldErrors& errors) {
  if (!read_object(j, path, {}, {"roll", "steer", "roll_rate", "steer_rate"}, errors)) return;
  if (j.contains("roll"))
    if (auto v = read_range(j, "roll", path, -roll_limit, roll_limit,
                            "must be within the roll limit, |roll| < " + num(roll_limit) + " rad", errors))
      x.roll = *v;
  if (j.contains("steer"))
    if (auto v = read_range(j, "steer", path, -std::numbers::pi / 2, std::numbers::pi / 2,
                            "must be within [-pi/2, pi/2] rad", errors))
      x.steer = *v;
  for (const char* k : {"roll_rate", "steer_rate"})
    if (j.contains(k))
      if (auto v = read_range(j, k, path, -50, 50, "must be within [-50, 50] rad/s", errors))
        (std::string_view(k) == "roll_rate" ? x.roll_rate : x.steer_rate) = *v;
}

void read_profile(const json& j, const std::string& path, double max_magnitude, double duration, sim::Profile& p,
                  FieldErrors& errors) {
  if (!read_object(j, path, {"shape", "magnitude"}, {"start", "length"}, errors)) return;
  if (j.contains("shape")) {
    const std::string f = field_path(path, "shape");
    if (auto s = read_string(j["shape"], f, 16, errors)) {
      if (*s == "constant")
        p.shape = sim::Profile::Shape::constant;
      else if (*s == "step")
        p.shape = sim::Profile::Shape::step;
      else if (*s == "pulse")
        p.shape = sim::Profile::Shape::pulse;
      else
        errors.add(f, json_text(j["shape"]), "must be \"constant\", \"step\" or \"pulse\"");
    }
  }
  if (j.contains("magnitude"))
    if (auto v = read_range(j, "magnitude", path, -max_magnitude, max_magnitude,
                            "must be within [-" + num(max_magnitude) + ", " + num(max_magnitude) + "]", errors))
      p.magnitude = *v;
  if (j.contains("start"))
    if (auto v = read_range(j, "start", path, 0, duration, "must be within [0, duration]", errors)) p.start = *v;
  if (p.shape == sim::Profile::Shape::pulse) {
    if (!j.contains("length"))
      errors.add(field_path(path, "length"), "", "a pulse needs its length (s)");
    else if (auto v = read_range(j, "length", path, 1e-6, limits::kMaxSimulationDuration,
                                 "must be within [1e-6, " + num(limits::kMaxSimulationDuration) + "] s", errors))
      p.length = *v;
  }
}

void read_push(const json& j, const std::string& path, double duration, sim::Push& p, FieldErrors& errors) {
  if (!read_object(j, path, {}, {"steer_torque", "lateral_force", "point"}, errors)) return;
  if (j.contains("steer_torque"))
    read_profile(j["steer_torque"], field_path(path, "steer_torque"), 1000, duration, p.steer_torque, errors);
  if (j.contains("lateral_force"))
    read_profile(j["lateral_force"], field_path(path, "lateral_force"), 10000, duration, p.lateral_force, errors);
  if (j.contains("point")) {
    const std::string f = field_path(path, "point");
    const json& pt = j["point"];
    if (read_object(pt, f, {"x", "z"}, {}, errors)) {
      p.point_x = read_range(pt, "x", f, -10, 10, "must be within [-10, 10] m", errors);
      p.point_z = read_range(pt, "z", f, -10, 10, "must be within [-10, 10] m", errors);
    }
  }
}

}  // namespace

std::optional<sim::Request> read_simulation(const json& j, const std::string& path, FieldErrors& errors) {
  const std::size_t before = errors.size();
  sim::Request r;
  r.max_evaluations = limits::kMaxSimulationEvaluations;
  if (!j.contains("speed")) {
    errors.add(field_path(path, "speed"), "", "is required");
  } else if (auto v = read_speed(j["speed"], field_path(path, "speed"), errors)) {
    r.initial.speed = *v;
  }
  if (j.contains("setting"))
    if (auto s = read_setting(j["setting"], field_path(path, "setting"), errors)) r.setting = *s;
  if (j.contains("duration"))
    if (auto v = read_range(j, "duration", path, 1e-3, limits::kMaxSimulationDuration,
                            "must be within [0.001, " + num(limits::kMaxSimulationDuration) + "] s", errors))
      r.duration = *v;
  if (j.contains("interval"))
    if (auto v = read_range(j, "interval", path, limits::kMinSampleInterval, limits::kMaxSimulationDuration,
                            "must be within [" + num(limits::kMinSampleInterval) + ", " +
                                num(limits::kMaxSimulationDuration) + "] s",
                            errors))
      r.interval = *v;
  if (std::floor(r.duration / r.interval + 1e-9) + 1 > static_cast<double>(limits::kMaxSimulationSamples))
    errors.add(field_path(path, "interval"), num(r.interval),
               "gives more than " + std::to_string(limits::kMaxSimulationSamples) +
                   " samples over the duration (duration / interval + 1)");
  if (j.contains("tolerance"))
    if (auto v = read_range(j, "tolerance", path, limits::kMinSimulationTolerance, limits::kMaxSimulationTolerance,
                            "must be within [" + num(limits::kMinSimulationTolerance) + ", " +
                                num(limits::kMaxSimulationTolerance) + "]",
                            errors))
      r.tolerance = *v;
  if (j.contains("roll_limit"))
    if (auto v = read_range(j, "roll_limit", path, 1e-3, 1.5, "must be within [0.001, 1.5] rad", errors))
      r.roll_limit = *v;
  if (j.contains("linear")) {
    const std::string f = field_path(path, "linear");
    if (j["linear"].is_boolean())
      r.linear = j["linear"].get<bool>();
    else
      errors.add(f, json_text(j["linear"]), "must be true or false");
  }
  if (j.contains("initial")) read_initial(j["initial"], field_path(path, "initial"), r.roll_limit, r.initial, errors);
  if (j.contains("push")) read_push(j["push"], field_path(path, "push"), r.duration, r.push, errors);
  if (errors.size() != before) return std::nullopt;
  return r;
}

std::optional<AccelerationsRequest> read_accelerations(const json& j, const std::string& path, FieldErrors& errors) {
  const std::size_t before = errors.size();
  AccelerationsRequest a;
  if (!j.contains("speed")) {
    errors.add(field_path(path, "speed"), "", "is required");
  } else if (auto v = read_speed(j["speed"], field_path(path, "speed"), errors)) {
    a.state.speed = *v;
  }
  if (j.contains("setting"))
    if (auto s = read_setting(j["setting"], field_path(path, "setting"), errors)) a.setting = *s;
  if (j.contains("steer_torque"))
    if (auto v = read_range(j, "steer_torque", path, -1000, 1000, "must be within [-1000, 1000] N m", errors))
      a.steer_torque = *v;
  if (j.contains("initial")) read_initial(j["initial"], field_path(path, "initial"), 1.5, a.state, errors);
  if (errors.size() != before) return std::nullopt;
  return a;
}

std::optional<TimeSeries> read_time_series_csv(std::string_view text, const std::string& field, FieldErrors& errors) {
  const std::size_t before = errors.size();
  TimeSeries ts;
  std::vector<std::string> header;
  std::size_t line_no = 0, pos = 0;
  int time_col = -1, speed_col = -1;
  std::vector<int> channel_cols;
  auto split = [](std::string_view line) {
    std::vector<std::string> cells;
    std::size_t a = 0;
    for (;;) {
      const std::size_t b = line.find(',', a);
      std::string c(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
      while (!c.empty() && (c.back() == ' ' || c.back() == '\r' || c.back() == '\t')) c.pop_back();
      while (!c.empty() && (c.front() == ' ' || c.front() == '\t')) c.erase(0, 1);
      cells.push_back(c);
      if (b == std::string_view::npos) break;
      a = b + 1;
    }
    return cells;
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    const std::vector<std::string> cells = split(line);
    const std::string where = field + ": line " + std::to_string(line_no);
    if (header.empty()) {
      header = cells;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string& h = cells[c];
        if (h == "time")
          time_col = static_cast<int>(c);
        else if (h == "speed")
          speed_col = static_cast<int>(c);
        else if (h == "roll" || h == "roll_rate" || h == "steer" || h == "steer_rate" || h == "yaw_rate") {
          channel_cols.push_back(static_cast<int>(c));
          ts.channel_names.push_back(h);
        } else {
          errors.add(where, h, "unknown column: time, roll, roll_rate, steer, steer_rate, yaw_rate, speed");
        }
      }
      if (time_col < 0) errors.add(where, line.size() > 80 ? std::string(line.substr(0, 80)) : std::string(line),
                                   "the header needs a \"time\" column");
      if (channel_cols.empty())
        errors.add(where, std::string(line.substr(0, 80)), "the header needs at least one channel column");
      if (errors.size() != before) return std::nullopt;
      ts.fit.channels.resize(channel_cols.size());
      continue;
    }
    if (ts.fit.t.size() >= limits::kMaxFitSamples) {
      errors.add(field, std::to_string(line_no), "more than " + std::to_string(limits::kMaxFitSamples) + " rows");
      return std::nullopt;
    }
    if (cells.size() != header.size()) {
      errors.add(where, std::to_string(cells.size()) + " cells", "must have " + std::to_string(header.size()) + " cells");
      return std::nullopt;
    }
    auto cell = [&](int c) -> std::optional<double> {
      const std::string& s = cells[static_cast<std::size_t>(c)];
      char* endp = nullptr;
      const double x = std::strtod(s.c_str(), &endp);
      if (s.empty() || endp != s.c_str() + s.size() || !std::isfinite(x)) {
        errors.add(where + ", " + header[static_cast<std::size_t>(c)], s.substr(0, 40), "must be a finite number");
        return std::nullopt;
      }
      return x;
    };
    const auto t = cell(time_col);
    if (!t) return std::nullopt;
    ts.fit.t.push_back(*t);
    for (std::size_t k = 0; k < channel_cols.size(); ++k) {
      const auto x = cell(channel_cols[k]);
      if (!x) return std::nullopt;
      ts.fit.channels[k].push_back(*x);
    }
    if (speed_col >= 0) {
      const auto v = cell(speed_col);
      if (!v) return std::nullopt;
      ts.speed.push_back(*v);
    }
  }
  if (header.empty()) {
    errors.add(field, "", "is empty: a header and rows are needed");
    return std::nullopt;
  }
  const std::size_t n = ts.fit.t.size();
  if (n < 40) {
    errors.add(field, std::to_string(n) + " rows", "needs at least 40 rows");
    return std::nullopt;
  }
  const double dt = (ts.fit.t.back() - ts.fit.t.front()) / static_cast<double>(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    const double step = ts.fit.t[i] - ts.fit.t[i - 1];
    if (!(dt > 0) || !(std::abs(step - dt) <= 1e-6 * dt)) {
      errors.add(field + ": time", num(ts.fit.t[i]), "times must ascend equally spaced (row " + std::to_string(i + 1) + ")");
      return std::nullopt;
    }
  }
  return ts;
}

}  // namespace bikestab
