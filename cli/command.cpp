#include "cli/command.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/presets.h"

namespace bikestab::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

Registrar::Registrar(std::string name, std::string usage, CommandFn fn) {
  registry().push_back({std::move(name), std::move(usage), fn});
}

Args::Args(int argc, char** argv, const std::set<std::string>& options, const std::set<std::string>& flags) {
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (flags.count(a)) {
      flags_.insert(a);
    } else if (options.count(a)) {
      if (i + 1 >= argc) throw UsageError(a + " needs a value");
      values_[a] = argv[++i];
    } else if (a.rfind("--", 0) == 0) {
      throw UsageError("unknown option '" + a + "'");
    } else {
      positional.push_back(a);
    }
  }
}

std::string Args::get(const std::string& o) const {
  auto it = values_.find(o);
  if (it == values_.end()) throw UsageError(o + " is required");
  return it->second;
}

double Args::number(const std::string& o) const {
  const std::string s = get(o);
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size()) throw UsageError(o + " must be a number, got '" + s + "'");
  return x;
}

Bike resolve_bike(const std::string& spec) {
  if (const Preset* p = find_preset(spec)) {
    Bike b;
    b.name = p->name;
    b.parametrisation = p->parametrisation;
    b.params = p->params;
    b.values = p->values;
    return b;
  }
  std::ifstream in(spec);
  if (!in) throw UsageError("'" + spec + "' is neither a preset (see `bikestab presets`) nor a readable file");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(spec + ": not valid JSON: " + e.what());
  }
  try {
    if (j.is_object() && (j.contains("parameters") || j.contains("preset"))) {
      Bike b = bike_from_json(j);
      if (b.name.empty()) b.name = spec;
      return b;
    }
    Bike b;
    b.name = spec;
    b.params = parse_parameters(j);
    validate(b.params);
    return b;
  } catch (const ValidationError& e) {
    auto errors = e.errors();
    for (auto& err : errors) err.field = spec + ": " + err.field;
    throw ValidationError(std::move(errors));
  }
}

Model model_of(const Args& a, const Bike& bike) {
  return a.has("--model") ? parse_model(a.get("--model"), "--model") : default_model(bike);
}

std::string fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

}  // namespace bikestab::cli
