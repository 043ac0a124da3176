// The subcommand registry of the bikestab executable, and what every subcommand shares:
// option parsing and the resolution of a BIKE argument (a preset name or a JSON file).
// A subcommand lives in its own file and registers itself:
//   BIKESTAB_COMMAND(eig, "eigenvalues and modes at one speed", cmd_eig);
#pragma once

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/bike_json.h"
#include "core/engine.h"

namespace bikestab::cli {

// A mistake in the command line itself; main prints it with a pointer to --help (exit 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using CommandFn = int (*)(int argc, char** argv);  // argv[1] is the subcommand name

struct Command {
  std::string name;
  std::string usage;  // one or more lines after "bikestab "
  CommandFn run;
};

std::vector<Command>& registry();
struct Registrar {
  Registrar(std::string name, std::string usage, CommandFn fn);
};
#define BIKESTAB_COMMAND(name, usage, fn) \
  static const ::bikestab::cli::Registrar bikestab_registrar_##name(#name, usage, fn)

// --key value options and --flag switches after the subcommand.
class Args {
 public:
  Args(int argc, char** argv, const std::set<std::string>& options, const std::set<std::string>& flags);
  bool flag(const std::string& f) const { return flags_.count(f) > 0; }
  bool has(const std::string& o) const { return values_.count(o) > 0; }
  std::string get(const std::string& o) const;  // UsageError when absent
  double number(const std::string& o) const;    // UsageError when absent or not a number
  std::vector<std::string> positional;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

// A preset name, or a JSON file (flat 26 parameters, {"parameters": ...} or {"preset": ...});
// validation errors are prefixed with the file name.
Bike resolve_bike(const std::string& spec);

// --model when given, else the bicycle's default model.
Model model_of(const Args& a, const Bike& bike);

// printf-style formatting of one number.
std::string fmt(const char* format, double x);

}  // namespace bikestab::cli
