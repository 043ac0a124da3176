#include "server/static_files.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

namespace bikestab::server {

namespace {

constexpr std::array<std::pair<std::string_view, std::string_view>, 12> kTypes = {{
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".json", "application/json"},
    {".map", "application/json"},
    {".txt", "text/plain; charset=utf-8"},
    {".LICENSE", "text/plain; charset=utf-8"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".ico", "image/x-icon"},
    {".woff2", "font/woff2"},
}};
constexpr std::string_view kUnknownType = "application/octet-stream";

std::string_view type_of(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  for (const auto& [e, type] : kTypes)
    if (e == ext) return type;
  return kUnknownType;
}

std::string etag_of(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a, 64 bits
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "\"%016llx\"", static_cast<unsigned long long>(h));
  return buf;
}

// Whether If-None-Match (a list of entity tags, or *) matches `etag`; weak tags compare too.
bool matches(std::string_view if_none_match, std::string_view etag) {
  std::size_t at = 0;
  while (at < if_none_match.size()) {
    std::size_t end = if_none_match.find(',', at);
    if (end == std::string_view::npos) end = if_none_match.size();
    std::string_view tag = if_none_match.substr(at, end - at);
    while (!tag.empty() && (tag.front() == ' ' || tag.front() == '\t')) tag.remove_prefix(1);
    while (!tag.empty() && (tag.back() == ' ' || tag.back() == '\t')) tag.remove_suffix(1);
    if (tag.rfind("W/", 0) == 0) tag.remove_prefix(2);
    if (tag == "*" || tag == etag) return true;
    at = end + 1;
  }
  return false;
}

}  // namespace

StaticFiles::StaticFiles(const std::string& root) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) return;
  root_ = std::filesystem::canonical(root, ec);
  if (ec) root_.clear();
}

std::optional<StaticAnswer> StaticFiles::get(std::string_view path, std::string_view if_none_match) const {
  if (!enabled() || path.empty() || path.front() != '/') return std::nullopt;
  // A decoded %00 (or any control character) ends the name for the C library; refuse it.
  if (std::any_of(path.begin(), path.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    return StaticAnswer{400, {}, {}, {}, {}};
  std::string rel(path.substr(1));
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  // No "..", ".", empty or hidden component, no backslash.
  std::size_t at = 0;
  while (at <= rel.size()) {
    std::size_t end = rel.find('/', at);
    if (end == std::string::npos) end = rel.size();
    const std::string_view part = std::string_view(rel).substr(at, end - at);
    if (part.empty() || part.front() == '.' || part.find('\\') != std::string_view::npos) return std::nullopt;
    at = end + 1;
  }
  std::error_code ec;
  const std::filesystem::path file = std::filesystem::canonical(root_ / rel, ec);
  if (ec) return std::nullopt;
  // Inside the root once every symlink is resolved, and a regular file.
  const auto [r, f] = std::mismatch(root_.begin(), root_.end(), file.begin(), file.end());
  if (r != root_.end() || f == file.end() || !std::filesystem::is_regular_file(file, ec)) return std::nullopt;

  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  StaticAnswer a;
  a.body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  a.content_type = type_of(file);
  a.etag = etag_of(a.body);
  a.cache_control = rel.rfind("vendor/", 0) == 0 ? "public, max-age=86400" : "no-cache";
  if (!if_none_match.empty() && matches(if_none_match, a.etag)) {
    a.status = 304;
    a.body.clear();
  }
  return a;
}

}  // namespace bikestab::server
