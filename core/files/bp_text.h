// The text files of BicycleParameters (moorepants/BicycleParameters) and of its rider data: one
// `name = value` a line, a value being a number with an optional standard deviation
// (`0.52962890621+/-0.00247550148476`, also `(1.23+/-0.04)e-05`) or a comma-separated list of
// such numbers (`d1 = 0.0370713+/-0.00004, 0.03703574+/-0.00004`); `#` starts a comment; spaces
// around `=` are optional. Used for <Name>Benchmark.txt, <Name>Measured.txt and the rider's
// <Rider><Bike>Benchmark.txt. (The Yeadon files, `name: value`, are another format.)
//
// Errors name the file, the line and the rule: a FieldError whose field is "<file>:<line>" (or
// "<file>:<line>: <name>" once the name is known), so the API, the CLI and the Python module
// report them like any other broken input rule.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/parameters.h"

namespace bikestab::files {

// A measured number: its value and standard deviation (0 when the file gives none).
struct Measured {
  double value = 0;
  double std = 0;
};

struct TextEntry {
  std::string name;
  std::vector<Measured> values;  // one, or the list
  int line = 0;                  // 1-based
};

struct TextFile {
  std::string file;  // as it is named in errors
  std::vector<TextEntry> entries;

  const TextEntry* find(std::string_view name) const;
  // The field of an error about entry `name` ("<file>:<line>: name", or "<file>: name" when the
  // name is absent).
  std::string field(std::string_view name) const;
};

// Reads the text; every malformed line (no `=`, an empty or non-identifier name, a value that is
// not a finite number, a negative standard deviation, a name given twice) is an error in
// `errors`. Returns what could be read.
TextFile read_text_file(std::string_view text, std::string file, FieldErrors& errors);
// Throws one ValidationError with every broken rule.
TextFile parse_text_file(std::string_view text, std::string file);

// One value of a file, a single number (not a list): nullopt and an error "missing" when absent,
// "a single number" when it is a list.
std::optional<Measured> require_single(const TextFile& f, std::string_view name, FieldErrors& errors);

// `name = value+/-std` lines in the given order (`name = value` when std is 0), each number with
// 17 significant digits so that reading the text back gives the same doubles.
std::string write_text_file(const std::vector<std::pair<std::string, Measured>>& entries);

}  // namespace bikestab::files
