// bikestab: the command-line entry point. CLI11 parses the command line into the subcommands
// that cli/*_command(s).cpp register (cli/command.h); errors go to stderr with the exit code:
//   0 ok   1 internal error   2 usage (the command line)   3 invalid input (the values)
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/design_key.h"
#include "core/input.h"

#ifndef BIKESTAB_VERSION
#error "BIKESTAB_VERSION (the project version) is defined by cli/CMakeLists.txt"
#endif

namespace bikestab::cli {
namespace {

constexpr const char* kFooter =
    "`bikestab COMMAND --help` describes a command and its flags.\n"
    "Exit codes: 0 ok, 1 internal error, 2 usage error, 3 invalid input.";

// The subcommand the command line chose (the deepest one), or the app itself.
const CLI::App* chosen(const CLI::App& app) {
  const CLI::App* cmd = &app;
  for (auto subs = cmd->get_subcommands(); !subs.empty(); subs = cmd->get_subcommands()) cmd = subs.front();
  return cmd;
}

// "bikestab study run"
std::string command_path(const CLI::App* cmd) {
  std::vector<std::string> names;
  for (; cmd; cmd = cmd->get_parent()) names.push_back(cmd->get_name());
  std::string path;
  for (auto it = names.rbegin(); it != names.rend(); ++it) path.append(path.empty() ? "" : " ").append(*it);
  return path;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The candidate nearest to `word`, when it is near enough to be what was meant.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (best.empty() || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  const std::size_t near = std::max<std::size_t>(2, word.size() / 3);
  return !best.empty() && best_distance <= near ? best : std::string();
}

std::vector<std::string> long_flags(const CLI::App* cmd) {
  std::vector<std::string> out;
  for (const CLI::Option* o : cmd->get_options())
    for (const auto& name : o->get_lnames()) out.push_back("--" + name);
  return out;
}

std::vector<std::string> subcommand_names(const CLI::App* cmd) {
  std::vector<std::string> out;
  for (const CLI::App* sub : cmd->get_subcommands([](const CLI::App*) { return true; })) out.push_back(sub->get_name());
  return out;
}

// What the user got wrong, in words: an unknown flag or command (with the nearest known one)
// before anything CLI11 found missing because of it; else CLI11's own message.
std::string usage_message(const CLI::App* cmd, const CLI::ParseError& e) {
  // What the command did not take may have been left to a parent (a flag before the command).
  for (const CLI::App* at = cmd; at; at = at->get_parent()) {
    for (const std::string& arg : at->remaining()) {
      if (arg.size() > 1 && arg[0] == '-') {
        const std::string flag = arg.substr(0, arg.find('='));
        const std::string guess = nearest(flag, long_flags(at));
        return "unknown option " + flag + (guess.empty() ? "" : " (did you mean " + guess + "?)");
      }
      if (!at->get_subcommands([](const CLI::App*) { return true; }).empty() && at == cmd) {
        const std::string guess = nearest(arg, subcommand_names(at));
        return "unknown command '" + arg + "'" + (guess.empty() ? "" : " (did you mean " + guess + "?)");
      }
      return "unexpected argument '" + arg + "'";
    }
  }
  if (e.get_name() == "RequiredError" && !cmd->get_subcommands([](const CLI::App*) { return true; }).empty()) {
    std::string names;
    for (const auto& n : subcommand_names(cmd)) names += (names.empty() ? "" : ", ") + n;
    return "a command is required: " + names;
  }
  return e.what();
}

void print_invalid_input(const ValidationError& e) {
  std::cerr << "bikestab: invalid input:\n";
  for (const auto& err : e.errors()) {
    std::cerr << "  " << terminal_text(err.field);
    if (!err.value.empty()) std::cerr << " = " << terminal_text(err.value);
    std::cerr << ": " << terminal_text(err.message) << "\n";
  }
}

int run(int argc, char** argv) {
  CLI::App app("bikestab: self-stability of bicycles (Whipple-Carvallo model)", "bikestab");
  app.set_version_flag("--version", "bikestab " BIKESTAB_VERSION "\nengine " + std::string(engine_version()),
                       "print the version of bikestab and of its engine");
  app.require_subcommand(1);
  for (Setup setup : setups()) setup(app);
  app.footer(kFooter);  // after the subcommands, which would inherit it

  if (argc < 2) {
    std::cerr << app.help();
    return 2;
  }
  const CLI::App* cmd = &app;
  try {
    app.parse(argc, argv);
    cmd = chosen(app);
    const Action* action = action_of(cmd);
    if (!action) throw UsageError("a command is required");
    return (*action)();
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    cmd = chosen(app);
    std::cerr << command_path(cmd) << ": " << terminal_text(usage_message(cmd, e)) << "\n(run `" << command_path(cmd)
              << " --help` for usage)\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << command_path(cmd) << ": " << terminal_text(e.what()) << "\n(run `" << command_path(cmd)
              << " --help` for usage)\n";
    return 2;
  } catch (const ValidationError& e) {
    print_invalid_input(e);
    return 3;
  } catch (const MalformedInput& e) {
    std::cerr << "bikestab: invalid input:\n  " << terminal_text(e.what()) << "\n";
    return 3;
  }
}

}  // namespace
}  // namespace bikestab::cli

int main(int argc, char** argv) {
  try {
    return bikestab::cli::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bikestab: internal error: " << bikestab::cli::terminal_text(e.what()) << "\n";
    return 1;
  }
}
