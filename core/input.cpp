#include "core/input.h"

#include "core/loads/loads_input.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/band_uncertainty.h"
#include "core/files/bp_bicycle.h"
#include "core/presets.h"
#include "core/steer_axis_inertia.h"
#include "core/sweep.h"

namespace bikestab {

namespace {

using nlohmann::json;

// ---- JSON text ----

// Builds the value like nlohmann's DOM parser, and keeps the path to the current value
// ("bicycle.overrides.c", "speeds[3]") for error messages.
class Sax {
 public:
  explicit Sax(int max_depth) : max_depth_(max_depth) {}

  bool null() { return value(nullptr); }
  bool boolean(bool b) { return value(b); }
  bool number_integer(json::number_integer_t x) { return value(x); }
  bool number_unsigned(json::number_unsigned_t x) { return value(x); }
  bool number_float(json::number_float_t x, const std::string& text) {
    if (underflows(x, text)) {
      underflow_ = true;
      error_token_ = text;
      return false;
    }
    return value(x);
  }
  bool string(std::string& s) { return value(std::move(s)); }
  bool binary(json::binary_t&) { return false; }  // not produced by the JSON parser
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(std::string& k) {
    Level& top = levels_.back();
    top.key = k;
    if (top.container->contains(k)) {
      duplicate_ = true;
      return false;
    }
    return true;
  }

  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& ex) {
    error_position_ = position;
    error_token_ = token;
    error_ = ex.what();
    overflow_ = ex.id == 406;
    return false;
  }

  // Where the parser stopped, for messages; "" at the top level.
  std::string path(bool pending_element) const {
    std::string out;
    for (const auto& l : levels_) {
      if (l.container->is_array()) {
        const long i = l.index + (pending_element && &l == &levels_.back() ? 1 : 0);
        out.append("[").append(std::to_string(i)).append("]");
      } else if (!l.key.empty()) {
        if (!out.empty()) out += '.';
        out += l.key;
      }
    }
    return out;
  }

  json root;
  std::size_t error_position_ = 0;
  std::string error_token_, error_;
  bool overflow_ = false, underflow_ = false, too_deep_ = false, duplicate_ = false;

 private:
  // A number written with a non-zero digit that the parser made 0 or subnormal (1e-400,
  // 1e-310): its value is not the one written.
  static bool underflows(double x, const std::string& text) {
    if (std::fpclassify(x) != FP_ZERO && std::fpclassify(x) != FP_SUBNORMAL) return false;
    const std::string mantissa = text.substr(0, text.find_first_of("eE"));
    return mantissa.find_first_of("123456789") != std::string::npos;
  }

  struct Level {
    json* container;
    std::string key;
    long index = -1;
  };

  json* place(json&& v) {
    if (levels_.empty()) {
      root = std::move(v);
      return &root;
    }
    Level& top = levels_.back();
    if (top.container->is_array()) {
      ++top.index;
      top.container->push_back(std::move(v));
      return &top.container->back();
    }
    json& slot = (*top.container)[top.key];
    slot = std::move(v);
    return &slot;
  }
  bool value(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json&& empty) {
    if (static_cast<int>(levels_.size()) >= max_depth_) {
      too_deep_ = true;
      return false;
    }
    levels_.push_back({place(std::move(empty)), {}, -1});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return true;
  }

  int max_depth_;
  std::vector<Level> levels_;
};

std::string without_exception_prefix(const std::string& what) {
  // "[json.exception.parse_error.101] parse error at ..." -> "parse error at ..."
  const auto end = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

// ---- Bicycles ----

template <class T>
std::optional<std::size_t> index_in(const T& names, std::string_view name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

// The index of a parameter name in parametrisation P ("lambda" is accepted for "lam").
std::optional<std::size_t> name_index(const Params&, std::string_view name) {
  return param_index(name);
}
std::optional<std::size_t> name_index(const multibody::SevillaParams&, std::string_view name) {
  return index_in(multibody::kSevillaNames, name);
}
constexpr std::string_view kind_of(const Params&) {
  return "benchmark";
}
constexpr std::string_view kind_of(const multibody::SevillaParams&) {
  return "sevilla";
}
constexpr std::size_t count_of(const Params&) {
  return Params::kCount;
}
constexpr std::size_t count_of(const multibody::SevillaParams&) {
  return multibody::SevillaParams::kCount;
}
std::string_view name_of(const Params&, std::size_t i) {
  return kParamNames[i];
}
std::string_view name_of(const multibody::SevillaParams&, std::size_t i) {
  return multibody::kSevillaNames[i];
}

// Every parameter of P from an object: each one given once, as a finite number.
template <class P>
void read_all(const json& obj, const std::string& path, P& p, FieldErrors& errors) {
  if (!obj.is_object()) {
    errors.add(path, json_text(obj), "must be a JSON object");
    return;
  }
  std::vector<bool> seen(count_of(p), false);
  for (const auto& [key, value] : obj.items()) {
    const std::string field = field_path(path, key);
    const auto idx = name_index(p, key);
    if (!idx) {
      errors.add(field, json_text(value),
                 "unknown field (expected one of the " + std::to_string(count_of(p)) + " " + std::string(kind_of(p)) +
                     " parameters)");
      continue;
    }
    if (seen[*idx]) {
      errors.add(field, json_text(value), "given twice (lam and lambda are the same parameter)");
      continue;
    }
    seen[*idx] = true;
    if (const auto x = read_number(value, field, errors)) p[*idx] = *x;
  }
  for (std::size_t i = 0; i < count_of(p); ++i)
    if (!seen[i]) errors.add(field_path(path, name_of(p, i)), "missing", "required field");
}

// Some parameters of P changed.
template <class P>
void read_overrides(const json& obj, const std::string& path, P& p, FieldErrors& errors) {
  if (!obj.is_object()) {
    errors.add(path, json_text(obj), "must be a JSON object");
    return;
  }
  for (const auto& [key, value] : obj.items()) {
    const std::string field = field_path(path, key);
    const auto idx = name_index(p, key);
    if (!idx) {
      errors.add(field, json_text(value), "unknown " + std::string(kind_of(p)) + " parameter");
      continue;
    }
    if (const auto x = read_number(value, field, errors)) p[*idx] = *x;
  }
}

// The physical rules, each bare parameter name placed under `where` (the object the user gave
// the numbers in); other fields under the bicycle's path.
void apply_rules(const Bicycle& b, const std::string& path, const std::string& where, FieldErrors& errors) {
  for (FieldError e : check(b)) {
    const bool bare = e.field.find('.') == std::string::npos;
    e.field = field_path(bare ? where : path, e.field);
    errors.add(std::move(e.field), std::move(e.value), std::move(e.message));
  }
}

bool any_parameter_name(const json& j) {
  for (const auto& item : j.items())
    if (param_index(item.key())) return true;
  return false;
}

const char* kBicycleShapes =
    "must hold \"preset\" (with optional \"overrides\"), \"parameters\" (with optional \"parametrisation\") or "
    "\"bicycleparameters\" (a BicycleParameters file: {\"benchmark_txt\": text} or {\"measured_txt\": text})";

// "parameters" without IHxx, IHxz, IHzz, and "front_frame_steer_axis": {"I_steer_axis", "I_perp",
// "I_product"} (core/steer_axis_inertia.h) in their place.
void read_with_steer_axis_inertia(const json& j, const std::string& path, Params& p, FieldErrors& errors) {
  const std::string sa = field_path(path, "front_frame_steer_axis");
  json params = j["parameters"];
  if (params.is_object()) {
    for (const char* n : {"IHxx", "IHxz", "IHzz"}) {
      if (params.contains(n)) {
        errors.add(field_path(field_path(path, "parameters"), n), json_text(params[n]),
                   "give the front frame's inertia either as IHxx, IHxz, IHzz or as \"front_frame_steer_axis\"");
        return;
      }
      params[n] = 0.0;  // placeholders, replaced below
    }
  }
  read_all(params, field_path(path, "parameters"), p, errors);
  const json& f = j["front_frame_steer_axis"];
  if (!read_object(f, sa, {"I_steer_axis", "I_perp", "I_product"}, {}, errors)) return;
  const auto axis = read_number(f["I_steer_axis"], field_path(sa, "I_steer_axis"), errors);
  const auto perp = read_number(f["I_perp"], field_path(sa, "I_perp"), errors);
  const auto product = read_number(f["I_product"], field_path(sa, "I_product"), errors);
  if (!axis || !perp || !product) return;
  apply_steer_axis_inertia(p, {*axis, *perp, *product});
  // the physical rules then name IHxx, IHxz, IHzz; say where they came from
  if (!(*axis >= p.mH * steer_axis_distance(p) * steer_axis_distance(p)))
    errors.add(field_path(sa, "I_steer_axis"), format_number(*axis),
               "the moment about the steer axis is at least mH d^2 (d = " + format_number(steer_axis_distance(p)) +
                   " m, the mass centre's distance from the axis)");
}

// {"benchmark_txt": text} or {"measured_txt": text}, with an optional "file" naming it in errors
// (core/files/bp_bicycle.h): the realised parameters and their uncertainty into `b`.
void read_bicycleparameters(const json& f, const std::string& path, Bicycle& b, FieldErrors& errors) {
  if (!read_object(f, path, {}, {"benchmark_txt", "measured_txt", "file"}, errors)) return;
  const bool bench = f.contains("benchmark_txt"), meas = f.contains("measured_txt");
  if (bench == meas) {
    errors.add(path, json_text(f), "must hold one of \"benchmark_txt\" and \"measured_txt\" (the file's text)");
    return;
  }
  const std::string key = bench ? "benchmark_txt" : "measured_txt";
  const auto text = read_string(f[key], field_path(path, key), limits::kMaxInputBytes, errors);
  std::optional<std::string> label = field_path(path, key);
  if (f.contains("file")) label = read_string(f["file"], field_path(path, "file"), limits::kMaxNameLength, errors);
  if (!text || !label) return;
  auto u = errors.attempt([&] {
    return bench ? files::read_benchmark_txt(*text, *label) : files::read_measured_txt(*text, *label);
  });
  if (!u) return;
  b.params = u->realised;
  b.uncertainty = ParamUncertainty{u->std, u->covariance};
  for (std::size_t i = 0; i < Params::kCount; ++i) b.uncertainty_given = b.uncertainty_given || u->std[i] > 0;
}

}  // namespace

json parse_json_text(std::string_view text, int max_depth) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw MalformedInput("", "the input is empty; expected a JSON object");
  Sax sax(max_depth);
  if (json::sax_parse(text, &sax)) return std::move(sax.root);

  if (sax.too_deep_)
    throw MalformedInput(sax.path(true), "the JSON is nested deeper than " + std::to_string(max_depth) +
                                             " levels (at field '" + sax.path(true) + "')");
  if (sax.duplicate_)
    throw MalformedInput(sax.path(false),
                         "the key '" + sax.path(false) + "' is given twice; each key of an object may appear once");
  const std::string at = sax.path(true);
  const std::string field = at.empty() ? "body" : at;
  const std::string& t = sax.error_token_;
  if (sax.overflow_) throw ValidationError({{field, t, "must be a finite number (this one overflows a double)"}});
  if (sax.underflow_)
    throw ValidationError({{field, t,
                            "must be 0 or of magnitude at least 2.2250738585072014e-308 (this one underflows a double "
                            "and would be read as 0 or with lost digits)"}});
  // The lexer stops at the first letter of NaN or Infinity: show the whole word.
  const std::size_t pos = sax.error_position_ > 0 ? sax.error_position_ - 1 : 0;
  if (pos < text.size() && (text[pos] == 'N' || text[pos] == 'I')) {
    std::size_t from = pos > 0 && text[pos - 1] == '-' ? pos - 1 : pos, to = pos;
    while (to < text.size() && to - from < 16 && std::isalpha(static_cast<unsigned char>(text[to]))) ++to;
    throw ValidationError({{field, std::string(text.substr(from, to - from)),
                            "must be a finite number: NaN and Infinity are not JSON numbers"}});
  }
  throw MalformedInput(at, "not valid JSON (byte " + std::to_string(sax.error_position_) +
                               (at.empty() ? "" : ", in field '" + at + "'") +
                               "): " + without_exception_prefix(sax.error_));
}

std::string json_text(const json& v) {
  return v.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string field_path(std::string_view path, std::string_view key) {
  std::string out(path);
  if (!out.empty()) out += '.';
  out += key;
  return out;
}

std::string field_index(std::string_view path, std::size_t i) {
  return std::string(path) + "[" + std::to_string(i) + "]";
}

bool read_object(const json& j, const std::string& path, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, FieldErrors& errors, std::string_view what) {
  if (!j.is_object()) {
    errors.add(path.empty() ? std::string(what) : path, json_text(j), "must be a JSON object");
    return false;
  }
  std::string allowed;
  for (auto list : {required, optional})
    for (auto f : list) allowed.append(allowed.empty() ? "" : ", ").append(f);
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (auto list : {required, optional})
      for (auto f : list) known = known || key == f;
    if (!known) errors.add(field_path(path, key), json_text(value), "unknown field (allowed: " + allowed + ")");
  }
  for (auto f : required)
    if (!j.contains(f)) errors.add(field_path(path, f), "missing", "required field");
  return true;
}

std::optional<double> read_number(const json& v, const std::string& path, FieldErrors& errors) {
  if (!v.is_number()) {
    errors.add(path, json_text(v), "must be a number");
    return std::nullopt;
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) {  // only from C++ callers: the JSON text parser refuses NaN and Infinity
    errors.add(path, format_number(x), "must be a finite number");
    return std::nullopt;
  }
  return x;
}

std::optional<std::int64_t> read_integer(const json& v, const std::string& path, std::int64_t lo, std::int64_t hi,
                                         FieldErrors& errors) {
  const bool whole = v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                               v.get<double>() == std::floor(v.get<double>()));
  if (!whole) {
    errors.add(path, json_text(v), "must be a whole number");
    return std::nullopt;
  }
  const double x = v.get<double>();
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
    errors.add(path, json_text(v), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return std::nullopt;
  }
  return v.is_number_unsigned() ? static_cast<std::int64_t>(v.get<std::uint64_t>()) : v.get<std::int64_t>();
}

std::optional<std::string> read_string(const json& v, const std::string& path, std::size_t max_length,
                                       FieldErrors& errors) {
  if (!v.is_string() || v.get_ref<const std::string&>().size() > max_length) {
    errors.add(path, json_text(v), "must be a string of at most " + std::to_string(max_length) + " characters");
    return std::nullopt;
  }
  return v.get<std::string>();
}

std::optional<Bicycle> read_preset_name(const std::string& name, const std::string& path, FieldErrors& errors) {
  const Preset* p = find_preset(name);
  if (!p) {
    errors.add(path, json_text(name), "unknown preset; GET /api/v1/bicycles or `bikestab presets` lists them");
    return std::nullopt;
  }
  Bicycle b = p->bicycle;
  b.uncertainty_given = false;  // the preset's standard deviations are shown on request only
  return b;
}

std::optional<Bicycle> read_bicycle(const json& j, const std::string& path, FieldErrors& errors) {
  const std::string self = path.empty() ? "bicycle" : path;
  if (!j.is_object()) {
    errors.add(self, json_text(j), "must be a JSON object");
    return std::nullopt;
  }
  if (j.contains("loads") || j.contains("rider")) {  // core/loads/loads_input.h
    json base = j;
    base.erase("loads");
    base.erase("rider");
    auto b = read_bicycle(base, path, errors);
    if (!b) return std::nullopt;
    return loads::read_bicycle_additions(j, path, std::move(*b), errors);
  }
  const std::size_t before = errors.size();
  Bicycle b;
  std::string where;  // the object that holds the numbers, for the physical rules
  if (j.contains("preset")) {
    read_object(j, path, {"preset"}, {"overrides", "std_dev"}, errors);
    const json& name = j["preset"];
    if (!name.is_string()) {
      errors.add(field_path(path, "preset"), json_text(name), "must be a preset name (a string)");
      return std::nullopt;
    }
    auto preset = read_preset_name(name.get<std::string>(), field_path(path, "preset"), errors);
    if (!preset) return std::nullopt;
    b = std::move(*preset);
    b.uncertainty_given = false;  // the preset's own standard deviations are shown on request only
    where = field_path(path, "overrides");
    if (j.contains("overrides"))
      std::visit([&](auto& p) { read_overrides(j["overrides"], where, p, errors); }, b.params);
  } else if (j.contains("parameters")) {
    read_object(j, path, {"parameters"},
                {"parametrisation", "name", "source", "description", "std_dev", "corrections", "front_frame_steer_axis"},
                errors);
    if (j.contains("name") && j["name"].is_string()) b.name = j["name"].get<std::string>();
    if (j.contains("parametrisation")) {
      const json& kind = j["parametrisation"];
      if (kind == "sevilla") {
        b.params = multibody::SevillaParams{};
      } else if (kind != "benchmark") {
        errors.add(field_path(path, "parametrisation"), json_text(kind), "must be \"benchmark\" or \"sevilla\"");
        return std::nullopt;
      }
    }
    where = field_path(path, "parameters");
    if (j.contains("front_frame_steer_axis") && b.parametrisation() == Parametrisation::benchmark) {
      read_with_steer_axis_inertia(j, path, std::get<Params>(b.params), errors);
    } else {
      if (j.contains("front_frame_steer_axis"))
        errors.add(field_path(path, "front_frame_steer_axis"), "sevilla",
                   "the front frame's steer-axis inertia is an input of the benchmark parametrisation");
      std::visit([&](auto& p) { read_all(j["parameters"], where, p, errors); }, b.params);
    }
  } else if (j.contains("bicycleparameters")) {
    read_object(j, path, {"bicycleparameters"}, {"name", "std_dev"}, errors);
    if (j.contains("name") && j["name"].is_string()) b.name = j["name"].get<std::string>();
    where = field_path(path, "bicycleparameters");
    read_bicycleparameters(j["bicycleparameters"], where, b, errors);
  } else if (any_parameter_name(j)) {
    // The flat object of the 26 benchmark numbers (the shape BicycleParameters prints).
    where = path;
    read_all(j, path, std::get<Params>(b.params), errors);
  } else {
    errors.add(self, json_text(j), kBicycleShapes);
    return std::nullopt;
  }
  if (j.contains("std_dev") && b.parametrisation() == Parametrisation::benchmark) {
    // Standard deviations given beside the numbers (or replacing a preset's or a file's)
    if (auto s = read_std_dev(j["std_dev"], field_path(path, "std_dev"), errors)) {
      b.uncertainty = ParamUncertainty{*s, std::nullopt};
      b.uncertainty_given = true;
    }
  }
  if (errors.size() != before) return std::nullopt;
  apply_rules(b, path, where, errors);
  if (errors.size() != before) return std::nullopt;
  return b;
}

Bicycle parse_bicycle(const json& j, const std::string& path) {
  FieldErrors errors;
  auto b = read_bicycle(j, path, errors);
  errors.throw_if_any();
  return std::move(*b);
}

std::optional<Model> read_model_name(const std::string& name, const std::string& path, FieldErrors& errors) {
  if (name == "closed-form") return Model::closed_form;
  if (name == "multibody") return Model::multibody;
  errors.add(path, json_text(name), "must be \"closed-form\" or \"multibody\"");
  return std::nullopt;
}

std::optional<Model> read_model(const json& v, const std::string& path, FieldErrors& errors) {
  if (!v.is_string()) {
    errors.add(path, json_text(v), "must be \"closed-form\" or \"multibody\"");
    return std::nullopt;
  }
  return read_model_name(v.get<std::string>(), path, errors);
}

Design make_design(Bicycle bicycle, std::optional<Model> model) {
  const Model m = model.value_or(default_model(bicycle.parametrisation()));
  return {std::move(bicycle), m};
}

json params_to_json(const Params& p) {
  json out = json::object();
  for (std::size_t i = 0; i < Params::kCount; ++i) out[std::string(kParamNames[i])] = p[i];
  return out;
}

json params_to_json(const BicycleParams& params) {
  return std::visit(
      [](const auto& p) {
        json out = json::object();
        for (std::size_t i = 0; i < count_of(p); ++i) out[std::string(name_of(p, i))] = p[i];
        return out;
      },
      params);
}

bool check_speed(double v, const std::string& path, FieldErrors& errors) {
  if (std::isfinite(v) && v >= 0 && v <= limits::kMaxSpeed) return true;
  errors.add(path, format_number(v),
             "speed must be a finite number of m/s in [0, " + format_number(limits::kMaxSpeed) + "]");
  return false;
}

std::optional<double> read_speed(const json& v, const std::string& path, FieldErrors& errors) {
  if (!v.is_number()) {
    errors.add(path, json_text(v), "must be a number");
    return std::nullopt;
  }
  const double x = v.get<double>();
  if (!check_speed(x, path, errors)) return std::nullopt;
  return x;
}

std::optional<std::vector<double>> speed_grid(double from, double to, double step, const GridFields& f,
                                              FieldErrors& errors) {
  const std::size_t before = errors.size();
  check_speed(from, f.from, errors);
  check_speed(to, f.to, errors);
  if (!(std::isfinite(step) && step > 0)) errors.add(f.step, format_number(step), "must be a finite number > 0");
  if (errors.size() != before) return std::nullopt;
  if (to < from) {
    errors.add(f.to, format_number(to), "must be >= " + f.from + " (" + format_number(from) + ")");
    return std::nullopt;
  }
  // Counted before anything is allocated: a tiny step must not exhaust memory.
  const double count = std::floor((to - from) / step + 1e-9) + 1;
  if (!(count <= static_cast<double>(limits::kMaxSweepSpeeds))) {
    errors.add(f.step, format_number(step),
               "gives " + format_number(count) + " speeds; at most " + std::to_string(limits::kMaxSweepSpeeds) +
                   " speeds per sweep (take a larger step or a narrower range)");
    return std::nullopt;
  }
  return speed_range(from, to, step);
}

std::optional<std::vector<double>> read_speeds(const json& s, const std::string& path, FieldErrors& errors) {
  const std::size_t before = errors.size();
  if (s.is_array()) {
    if (s.empty()) {
      errors.add(path, "[]", "must hold at least one speed");
      return std::nullopt;
    }
    if (s.size() > limits::kMaxSweepSpeeds) {
      errors.add(path, std::to_string(s.size()) + " speeds",
                 "at most " + std::to_string(limits::kMaxSweepSpeeds) + " speeds per sweep");
      return std::nullopt;
    }
    std::vector<double> out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      if (const auto v = read_speed(s[i], field_index(path, i), errors)) out.push_back(*v);
    if (errors.size() != before) return std::nullopt;
    return out;
  }
  if (!s.is_object()) {
    errors.add(path, json_text(s), "must be {\"from\": a, \"to\": b, \"step\": s} or an array of speeds");
    return std::nullopt;
  }
  const GridFields f{field_path(path, "from"), field_path(path, "to"), field_path(path, "step")};
  read_object(s, path, {"from", "to", "step"}, {}, errors);
  if (errors.size() != before) return std::nullopt;
  const auto from = read_number(s["from"], f.from, errors);
  const auto to = read_number(s["to"], f.to, errors);
  const auto step = read_number(s["step"], f.step, errors);
  if (errors.size() != before) return std::nullopt;
  return speed_grid(*from, *to, *step, f, errors);
}

}  // namespace bikestab
