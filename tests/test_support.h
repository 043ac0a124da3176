// Shared test helpers: the published reference data and the tolerance tiers.
#pragma once

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "core/presets.h"

namespace bikestab::test {

// Tolerance tiers (docs/notation.md, "Tolerances"):
// published 40-digit benchmark values: 1e-12 absolute. The reference file's 40-digit values are
// exact for lam = pi/10; double arithmetic on O(1..100) numbers keeps ~1e-14, so 1e-12 leaves
// two digits of margin and still fails on any real formula error.
inline constexpr double kPublished = 1e-12;
// Two algorithms for the same quantity in double precision (our quartic solver against Eigen's
// general eigensolver, exact bands against an eigenvalue scan): 1e-9 relative.
inline constexpr double kTwoAlgorithms = 1e-9;

inline nlohmann::json reference() {
  std::ifstream in(std::string(BIKESTAB_TEST_DATA_DIR) + "/meijaard2007.json");
  return nlohmann::json::parse(in);
}

inline long double digits(const nlohmann::json& s) {
  return std::stold(s.get<std::string>());
}

inline const Params& preset(const std::string& name) {
  return std::get<Params>(find_preset(name)->bicycle.params);
}

// A two-mass skate: the benchmark with wheels of zero radius, mass and inertia (a realisable
// design whose gyroscopic terms must be zero, not 0/0).
inline Params skate() {
  Params p = preset("benchmark");
  p.rR = p.rF = 0;
  p.mR = p.mF = 0;
  p.IRxx = p.IRyy = p.IFxx = p.IFyy = 0;
  return p;
}

// Waits (bounded) until `ready()` holds; false after `limit`. Never a timing assertion.
template <class F>
bool eventually(F&& ready, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// The bikestab executable of this build run with `args` (a shell command line): its exit status
// (-1 when it did not exit) and its stdout, with stderr too when `with_stderr` (else dropped).
struct CliRun {
  int status;
  std::string out;
};
inline CliRun run_cli(const std::string& args, bool with_stderr = false) {
  const std::string cmd = std::string(BIKESTAB_BINARY) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* f = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
  const int st = pclose(f);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

}  // namespace bikestab::test
