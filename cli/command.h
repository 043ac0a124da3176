// What the subcommands of the bikestab executable share: the registry through which each file
// adds its subcommands to the CLI11 app, the flags that mean the same thing in every command
// (--bike, --model, --json, --csv, --db), and the reading of their values through the input
// boundary (core/input.h).
//
// A file of subcommands registers one setup function:
//   void add_engine_commands(CLI::App& app) {
//     auto o = std::make_shared<EigOptions>();
//     CLI::App* cmd = add_command(app, "eig", "eigenvalues and modes at one speed", [o] { return eig(*o); });
//     add_design_flags(*cmd, o->design);
//     ...
//   }
//   BIKESTAB_COMMANDS(add_engine_commands);
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/design.h"
#include "core/parameters.h"

namespace bikestab::cli {

// A mistake in the command line that CLI11 cannot see (a study ID that names no study, a file
// that cannot be opened); main prints it with a pointer to --help (exit 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---- The registry ----

using Setup = void (*)(CLI::App& app);
std::vector<Setup>& setups();
struct Registrar {
  explicit Registrar(Setup setup);
};
#define BIKESTAB_COMMANDS(fn) static const ::bikestab::cli::Registrar bikestab_commands_##fn(fn)

// What a subcommand does once its command line has been parsed; returns the exit code.
using Action = std::function<int()>;
// A subcommand of `parent` (the app, or a group such as `study`) that runs `action`.
CLI::App* add_command(CLI::App& parent, const std::string& name, const std::string& description, Action action);
// The action of a subcommand; nullptr for one without (a group).
const Action* action_of(const CLI::App* cmd);

// ---- The shared flags ----

struct DesignFlags {
  std::string bike;
  std::string model;
  CLI::Option* model_option = nullptr;  // null when the command has no --model
  std::vector<std::string> loads;       // --load JSON (core/loads/loads_input.h), repeatable
  std::string rider, rider_cfg;         // --rider NAME|YeadonMeas.txt, --rider-cfg YeadonCFG.txt
};
// --bike BIKE (required) and, when `with_model`, --model M.
void add_design_flags(CLI::App& cmd, DesignFlags& f, bool with_model = true);

struct OutputFlags {
  bool json = false;
  bool csv = false;
};
// --json and, when `with_csv` (the command prints a table), --csv; the two exclude each other.
void add_output_flags(CLI::App& cmd, OutputFlags& f, bool with_csv);

// --db FILE, the SQLite database shared with `bikestab serve`.
void add_db_flag(CLI::App& cmd, std::string& db);

// ---- Reading the values through the boundary ----
// Each reader adds every broken rule to `errors`, so that a command reports the mistakes of all
// its flags together (errors.throw_if_any(): exit 3).

// The text of an input file, at most limits::kMaxInputBytes. Errors on the field `path`.
std::optional<std::string> read_input_file(const std::string& path, FieldErrors& errors);
// An input file as JSON (core parse_json_text); nullopt when it could not be read. Every error,
// the parser's too, is on a field prefixed with "<path>: ".
std::optional<nlohmann::json> read_json_file(const std::string& path, FieldErrors& errors);

// --bike: a preset name, or a bicycle file (any of the JSON forms of core/input.h) whose field
// errors are prefixed with "<file>: " ("bad.json: overrides.zB"). A file without a "name" is
// named after its path.
std::optional<Bicycle> read_bike_flag(const std::string& value, FieldErrors& errors);
// --bike and --model; the bicycle's default model when --model is absent.
std::optional<Design> read_design_flags(const DesignFlags& f, FieldErrors& errors);
// --speed and the like: core check_speed.
std::optional<double> read_speed_flag(double v, const std::string& flag, FieldErrors& errors);

// The errors of `from`, each field prefixed, added to `into`.
void add_prefixed(FieldErrors& into, FieldErrors&& from, const std::string& prefix);

// ---- Output ----

// printf-style formatting of one number.
std::string fmt(const char* format, double x);
// Text from users (a study's name, a bicycle's name, a field of a file) as it may reach a
// terminal: control characters (C0, DEL, C1 such as U+009B CSI), the bidirectional overrides
// (U+202A-U+202E, U+2066-U+2069) and bytes that are not UTF-8 are written as \xNN or \uNNNN,
// so that no escape sequence in the text acts on the terminal. Backslashes are kept as they are.
std::string terminal_text(std::string_view s);
// A CSV cell of terminal_text(s): quoted (RFC 4180) when it holds a comma or a quote.
std::string csv_cell(const std::string& s);
// A JSON document as --json prints it: compact (the bytes the API answers), then a newline.
void print_json(const std::string& text);
void print_json(const nlohmann::json& j);

}  // namespace bikestab::cli
