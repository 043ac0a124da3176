#include "cli/command.h"

#include "core/files/bp_bicycle.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "core/files/bp_bicycle.h"
#include "core/input.h"
#include "core/limits.h"
#include "core/loads/loads_input.h"
#include "core/presets.h"

namespace bikestab::cli {

std::vector<Setup>& setups() {
  static std::vector<Setup> list;
  return list;
}

Registrar::Registrar(Setup setup) {
  setups().push_back(setup);
}

namespace {
std::map<const CLI::App*, Action>& actions() {
  static std::map<const CLI::App*, Action> map;
  return map;
}
}  // namespace

CLI::App* add_command(CLI::App& parent, const std::string& name, const std::string& description, Action action) {
  CLI::App* cmd = parent.add_subcommand(name, description);
  actions()[cmd] = std::move(action);
  return cmd;
}

const Action* action_of(const CLI::App* cmd) {
  const auto it = actions().find(cmd);
  return it == actions().end() ? nullptr : &it->second;
}

void add_design_flags(CLI::App& cmd, DesignFlags& f, bool with_model) {
  cmd.footer("BIKE is a preset name (`bikestab presets`) or a JSON file (at most " +
             std::to_string(limits::kMaxInputBytes / 1024) +
             " KiB): the 26 benchmark parameters, flat or\n"
             "as {\"parameters\": {...}}; {\"parametrisation\": \"sevilla\", \"parameters\": {...}} (25 numbers); or\n"
             "{\"preset\": \"benchmark\", \"overrides\": {...}}.");
  cmd.add_option("--bike", f.bike, "a preset name (`bikestab presets`) or a bicycle JSON file")
      ->required()
      ->type_name("BIKE");
  cmd.add_option("--load", f.loads,
                 "a load fixed to the bicycle, as JSON: {\"body\": \"rear\"|\"front\", \"shape\": "
                 "\"point\"|\"cuboid\"|\"cylinder\", \"mass\": kg, \"position\": [x, z], ...} (repeatable; docs/RIDERS.md)")
      ->type_name("JSON");
  cmd.add_option("--rider", f.rider,
                 "a Yeadon rider seated on the bicycle: a rider of the BicycleParameters data set (jason, ...) "
                 "or a <Rider>YeadonMeas.txt file")
      ->type_name("RIDER");
  cmd.add_option("--rider-cfg", f.rider_cfg, "the rider's posture, a <Rider><Bike>YeadonCFG.txt file")
      ->type_name("FILE");
  if (with_model)
    f.model_option = cmd.add_option("--model", f.model,
                                    "closed-form or multibody (default: closed-form for benchmark bicycles, "
                                    "multibody for sevilla ones)")
                         ->type_name("M");
}

void add_output_flags(CLI::App& cmd, OutputFlags& f, bool with_csv) {
  CLI::Option* json = cmd.add_flag("--json", f.json, "print JSON (compact, as the HTTP API answers)");
  if (with_csv) cmd.add_flag("--csv", f.csv, "print the table as CSV")->excludes(json);
}

void add_db_flag(CLI::App& cmd, std::string& db) {
  cmd.add_option("--db", db, "the SQLite database of results and studies (serve and study share it)")
      ->type_name("FILE")
      ->capture_default_str();
}

std::optional<std::string> read_input_file(const std::string& path, FieldErrors& errors) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) {
    errors.add(path, "", "cannot read the file");
    return std::nullopt;
  }
  // Read at most one byte beyond the limit: also bounded for a pipe or /dev/stdin.
  std::string text(limits::kMaxInputBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > limits::kMaxInputBytes) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    errors.add(path,
               ec ? "more than " + std::to_string(limits::kMaxInputBytes) + " bytes" : std::to_string(size) + " bytes",
               "an input file is at most " + std::to_string(limits::kMaxInputBytes) + " bytes");
    return std::nullopt;
  }
  return text;
}

std::optional<nlohmann::json> read_json_file(const std::string& path, FieldErrors& errors) {
  const auto text = read_input_file(path, errors);
  if (!text) return std::nullopt;
  try {
    return parse_json_text(*text);
  } catch (const MalformedInput& e) {
    errors.add(path, "", e.what());
  } catch (const ValidationError& e) {
    // A number that overflows, NaN: on the field where it stood ("body" for the whole file).
    for (const FieldError& err : e.errors())
      errors.add(err.field == "body" ? path : path + ": " + err.field, err.value, err.message);
  }
  return std::nullopt;
}

void add_prefixed(FieldErrors& into, FieldErrors&& from, const std::string& prefix) {
  try {
    from.throw_if_any();
  } catch (const ValidationError& e) {
    into.add(e, prefix);
  }
}

// A BicycleParameters file (<Name>Benchmark.txt, <Name>Measured.txt) or data folder
// (`path/to/data:Browser`), read through the input boundary as {"bicycleparameters": ...}; nullopt
// (and no error) when `value` is neither.
std::optional<std::optional<Bicycle>> read_bicycleparameters_flag(const std::string& value, FieldErrors& errors) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::string file, name;
  if (const auto colon = value.rfind(':');
      colon != std::string::npos && colon > 0 && fs::is_directory(value.substr(0, colon), ec)) {
    name = value.substr(colon + 1);
    try {
      file = files::bicycleparameters_file(value.substr(0, colon), name, "--bike");
    } catch (const ValidationError& e) {
      errors.add(e);
      return std::optional<Bicycle>();
    }
  } else if ((value.ends_with("Benchmark.txt") || value.ends_with("Measured.txt")) && fs::is_regular_file(value, ec)) {
    file = value;
    name = fs::path(value).filename().string();
    name = name.substr(0, name.size() - (value.ends_with("Benchmark.txt") ? 13 : 12));
  } else {
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const char* key = file.ends_with("Measured.txt") ? "measured_txt" : "benchmark_txt";
  const nlohmann::json j = {{"name", name}, {"bicycleparameters", {{key, text.str()}, {"file", file}}}};
  FieldErrors file_errors;
  auto bike = read_bicycle(j, "", file_errors);
  if (!file_errors.empty()) {
    // the fields already name the file and the line
    try {
      file_errors.throw_if_any();
    } catch (const ValidationError& e) {
      for (FieldError err : e.errors()) {
        if (err.field.starts_with("bicycleparameters.")) err.field = file;
        errors.add(std::move(err.field), std::move(err.value), std::move(err.message));
      }
    }
    return std::optional<Bicycle>();
  }
  return bike;
}

std::optional<Bicycle> read_bike_flag(const std::string& value, FieldErrors& errors) {
  if (auto bp = read_bicycleparameters_flag(value, errors)) return std::move(*bp);
  // A preset first (as ever), then a file.
  std::error_code ec;
  if (find_preset(value) || !std::filesystem::exists(value, ec)) {
    // A file name mistyped is not called an unknown preset.
    if (!find_preset(value) && (value.find('/') != std::string::npos || value.ends_with(".json"))) {
      errors.add("--bike", json_text(value), "no such file (nor a preset; `bikestab presets` lists them)");
      return std::nullopt;
    }
    return read_preset_name(value, "--bike", errors);
  }
  const auto j = read_json_file(value, errors);
  if (!j) return std::nullopt;
  FieldErrors file_errors;
  auto bike = read_bicycle(*j, "", file_errors);
  if (!file_errors.empty()) {
    add_prefixed(errors, std::move(file_errors), value + ": ");
    return std::nullopt;
  }
  if (bike && bike->name.empty()) bike->name = value;
  return bike;
}

namespace {

std::optional<std::string> read_text_flag(const std::string& file, const std::string& flag, FieldErrors& errors) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    errors.add(flag, json_text(file), "cannot read the file");
    return std::nullopt;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// --load and --rider: the bicycle with them applied (core/loads/loads_input.h), errors on the flags.
std::optional<Bicycle> apply_addition_flags(const DesignFlags& f, Bicycle bike, FieldErrors& errors) {
  nlohmann::json add = nlohmann::json::object();
  const std::size_t before = errors.size();
  for (std::size_t i = 0; i < f.loads.size(); ++i) {
    try {
      add["loads"].push_back(parse_json_text(f.loads[i]));
    } catch (const std::exception& e) {
      errors.add(field_index("--load", i), json_text(f.loads[i]), std::string("not a JSON load: ") + e.what());
    }
  }
  if (!f.rider.empty()) {
    std::error_code ec;
    if (std::filesystem::exists(f.rider, ec)) {
      if (auto t = read_text_flag(f.rider, "--rider", errors)) add["rider"]["yeadon_meas"] = *t;
    } else {
      add["rider"]["preset"] = f.rider;
    }
    if (!f.rider_cfg.empty())
      if (auto t = read_text_flag(f.rider_cfg, "--rider-cfg", errors)) add["rider"]["yeadon_cfg"] = *t;
  }
  if (errors.size() != before) return std::nullopt;
  FieldErrors sub;
  auto out = loads::read_bicycle_additions(add, "", std::move(bike), sub);
  try {
    sub.throw_if_any();
  } catch (const ValidationError& e) {
    for (FieldError err : e.errors()) {
      if (err.field.starts_with("loads"))
        err.field = "--load" + err.field.substr(5);
      else if (err.field.starts_with("rider.yeadon_meas"))
        err.field = f.rider + err.field.substr(17);
      else if (err.field.starts_with("rider.yeadon_cfg"))
        err.field = f.rider_cfg + err.field.substr(16);
      else if (err.field.starts_with("rider"))
        err.field = "--rider" + err.field.substr(5);
      errors.add(err.field, err.value, err.message);
    }
    return std::nullopt;
  }
  return out;
}

}  // namespace

std::optional<Design> read_design_flags(const DesignFlags& f, FieldErrors& errors) {
  auto bike = read_bike_flag(f.bike, errors);
  if (bike && (!f.loads.empty() || !f.rider.empty())) bike = apply_addition_flags(f, std::move(*bike), errors);
  std::optional<Model> model;
  bool model_ok = true;
  if (f.model_option && f.model_option->count() > 0) {
    model = read_model_name(f.model, "--model", errors);
    model_ok = model.has_value();
  }
  if (!bike || !model_ok) return std::nullopt;
  return make_design(std::move(*bike), model);
}

std::optional<double> read_speed_flag(double v, const std::string& flag, FieldErrors& errors) {
  if (!check_speed(v, flag, errors)) return std::nullopt;
  return v;
}

std::string fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

std::string terminal_text(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  auto escape = [&out](const char* format, unsigned v) {
    char buf[8];
    std::snprintf(buf, sizeof buf, format, v);
    out += buf;
  };
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) {
        escape("\\x%02x", c);
      } else {
        out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    // A UTF-8 sequence: its length from the lead byte, continuation bytes 10xxxxxx, no overlong
    // forms, no surrogates, at most U+10FFFF.
    const std::size_t n = c >= 0xc2 && c < 0xe0 ? 2 : c >= 0xe0 && c < 0xf0 ? 3 : c >= 0xf0 && c < 0xf5 ? 4 : 0;
    char32_t cp = n == 2 ? c & 0x1fU : n == 3 ? c & 0x0fU : c & 0x07U;
    bool valid = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; valid && k < n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      valid = (b & 0xc0U) == 0x80;
      cp = (cp << 6U) | (b & 0x3fU);
    }
    valid = valid && !(n == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) &&
            !(n == 4 && (cp < 0x10000 || cp > 0x10ffff));
    if (!valid) {
      escape("\\x%02x", c);
      ++i;
      continue;
    }
    if ((cp >= 0x80 && cp <= 0x9f) || (cp >= 0x202a && cp <= 0x202e) || (cp >= 0x2066 && cp <= 0x2069)) {
      escape("\\u%04x", static_cast<unsigned>(cp));
    } else {
      out.append(s.substr(i, n));
    }
    i += n;
  }
  return out;
}

std::string csv_cell(const std::string& text) {
  std::string s = terminal_text(text);
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void print_json(const std::string& text) {
  std::cout << text << "\n";
}

void print_json(const nlohmann::json& j) {
  print_json(json_text(j));
}

}  // namespace bikestab::cli
