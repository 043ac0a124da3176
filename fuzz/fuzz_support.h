// What the fuzz targets share: the one rule of the input boundary (core/input.h) as an
// oracle. Bad input must end as an input error, ValidationError (422 / exit 2) or
// MalformedInput (400 / exit 3); any other exception escaping is a finding (a 500 in the API),
// reported like a crash so that libFuzzer keeps the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include "core/input.h"
#include "core/parameters.h"

namespace bikestab::fuzz {

[[noreturn]] inline void finding(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "FINDING in %.*s: %.*s\n", static_cast<int>(what.size()), what.data(),
               static_cast<int>(detail.size()), detail.data());
  std::abort();
}

// Runs `f`; input errors are the boundary doing its job.
template <class F>
void only_input_errors(std::string_view what, F&& f) {
  try {
    f();
  } catch (const ValidationError&) {
  } catch (const MalformedInput&) {
  } catch (const std::exception& e) {
    finding(what, std::string(typeid(e).name()) + ": " + e.what());
  }
}

// The fuzzer's bytes as text, or nothing beyond the size every front end refuses first
// (core/limits.h kMaxInputBytes: the server's body limit, the CLI's file limit).
inline bool within_input_limit(std::size_t size) {
  return size <= limits::kMaxInputBytes;
}

}  // namespace bikestab::fuzz
