// bikestab: the command-line entry point. Dispatches to the registered subcommands
// (cli/*_commands.cpp); errors go to stderr with a non-zero exit code.
#include <algorithm>
#include <iostream>

#include "cli/command.h"

namespace bikestab::cli {
namespace {

void usage(std::ostream& out) {
  out << "bikestab: self-stability of bicycles (Whipple-Carvallo model)\n\nusage:\n";
  auto commands = registry();
  std::sort(commands.begin(), commands.end(), [](auto& a, auto& b) { return a.name < b.name; });
  for (const auto& c : commands) out << "  bikestab " << c.usage << "\n";
  out << "\nBIKE is a preset name (see `bikestab presets`) or a JSON file: the 26 benchmark parameters,\n"
         "flat or as {\"parameters\": {...}}, or {\"parametrisation\": \"sevilla\", \"parameters\": {...}}.\n"
         "Speeds in m/s. M is closed-form or multibody (default: closed-form for benchmark bicycles,\n"
         "multibody for sevilla ones).\n";
}

int run(int argc, char** argv) {
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "help" || cmd == "-h") {
    usage(std::cout);
    return 0;
  }
  for (const auto& c : registry())
    if (c.name == cmd) return c.run(argc, argv);
  throw UsageError("unknown command '" + cmd + "'");
}

}  // namespace
}  // namespace bikestab::cli

int main(int argc, char** argv) {
  using namespace bikestab;
  try {
    return cli::run(argc, argv);
  } catch (const cli::UsageError& e) {
    std::cerr << "bikestab: " << e.what() << "\n(run `bikestab --help` for usage)\n";
    return 2;
  } catch (const ValidationError& e) {
    std::cerr << "bikestab: invalid input:\n";
    for (const auto& err : e.errors()) std::cerr << "  " << err.field << " = " << err.value << ": " << err.message << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "bikestab: internal error: " << e.what() << "\n";
    return 1;
  }
}
