#include "core/files/bp_text.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

namespace bikestab::files {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool is_name(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::optional<double> to_double(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

// "v", "v+/-s" or "(v+/-s)eN".
std::optional<Measured> to_measured(std::string_view s) {
  s = trim(s);
  double scale = 1;
  if (!s.empty() && s.front() == '(') {
    const auto close = s.find(')');
    if (close == std::string_view::npos) return std::nullopt;
    const std::string_view exponent = s.substr(close + 1);
    if (!exponent.empty()) {
      if (exponent.front() != 'e' && exponent.front() != 'E') return std::nullopt;
      const auto e = to_double(exponent.substr(1));
      if (!e || *e != std::floor(*e)) return std::nullopt;
      scale = std::pow(10.0, *e);
    }
    s = s.substr(1, close - 1);
  }
  Measured m;
  const auto pm = s.find("+/-");
  const auto v = to_double(s.substr(0, pm));
  if (!v) return std::nullopt;
  m.value = *v * scale;
  if (pm != std::string_view::npos) {
    const auto d = to_double(s.substr(pm + 3));
    if (!d) return std::nullopt;
    m.std = *d * scale;
  }
  if (!std::isfinite(m.value) || !std::isfinite(m.std)) return std::nullopt;
  return m;
}

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

const TextEntry* TextFile::find(std::string_view name) const {
  for (const TextEntry& e : entries)
    if (e.name == name) return &e;
  return nullptr;
}

std::string TextFile::field(std::string_view name) const {
  std::string out = file;
  if (const TextEntry* e = find(name)) {
    out += ':';
    out += std::to_string(e->line);
  }
  out += ": ";
  out += name;
  return out;
}

TextFile read_text_file(std::string_view text, std::string file, FieldErrors& errors) {
  TextFile out;
  out.file = std::move(file);
  std::set<std::string, std::less<>> seen;
  int line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = out.file + ":" + std::to_string(line_no);
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) {
      errors.add(where, std::string(line), "a line is `name = value`: no '=' found");
      continue;
    }
    const std::string_view name = trim(line.substr(0, eq));
    const std::string_view rest = trim(line.substr(eq + 1));
    if (!is_name(name)) {
      errors.add(where, std::string(name), "a name is letters, digits and '_', starting with a letter");
      continue;
    }
    const std::string field = where + ": " + std::string(name);
    if (seen.count(name)) {
      errors.add(field, std::string(rest), "the name is given twice in the file");
      continue;
    }
    seen.insert(std::string(name));
    TextEntry entry{std::string(name), {}, line_no};
    bool ok = !rest.empty();
    std::string rule =
        "a value is a finite number, optionally with '+/-' and its standard deviation, or a comma-separated "
        "list of them";
    for (std::string_view items = rest; ok;) {
      const auto comma = items.find(',');
      const auto m = to_measured(items.substr(0, comma));
      if (!m || m->std < 0) {
        if (m) rule = "a standard deviation is not negative";
        ok = false;
        break;
      }
      entry.values.push_back(*m);
      if (comma == std::string_view::npos) break;
      items = items.substr(comma + 1);
    }
    if (!ok) {
      errors.add(field, std::string(rest), rule);
      continue;
    }
    out.entries.push_back(std::move(entry));
  }
  return out;
}

TextFile parse_text_file(std::string_view text, std::string file) {
  FieldErrors errors;
  TextFile f = read_text_file(text, std::move(file), errors);
  errors.throw_if_any();
  return f;
}

std::optional<Measured> require_single(const TextFile& f, std::string_view name, FieldErrors& errors) {
  const TextEntry* e = f.find(name);
  if (!e) {
    errors.add(f.field(name), "missing", "the file must give this value");
    return std::nullopt;
  }
  if (e->values.size() != 1) {
    errors.add(f.field(name), std::to_string(e->values.size()) + " values", "a single number");
    return std::nullopt;
  }
  return e->values[0];
}

std::string write_text_file(const std::vector<std::pair<std::string, Measured>>& entries) {
  std::string out;
  for (const auto& [name, m] : entries) {
    out += name + " = " + number_text(m.value);
    if (m.std != 0) out += "+/-" + number_text(m.std);
    out += '\n';
  }
  return out;
}

}  // namespace bikestab::files
