// The web page's files (web/, built into <build>/web), served at / by server.cpp: only regular
// files whose canonical path (symlinks resolved) lies inside the root, never a dotfile, a path
// with a control character (a decoded %00) or a `..`; the type from the served file's
// extension, with charset=utf-8 on text; a strong ETag (FNV-1a of the bytes) answered with 304
// for a matching If-None-Match; Cache-Control "no-cache" (revalidate each time) for the page's
// own files and "public, max-age=86400" for vendor/ (uPlot, which changes only with the lock
// file). No httplib here: server.cpp writes the answer.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace bikestab::server {

struct StaticAnswer {
  int status = 200;  // 200, 304, or 400 (a control character in the path)
  std::string body;  // empty for 304
  std::string content_type, etag, cache_control;
};

class StaticFiles {
 public:
  // `root` need not exist: then nothing is served (enabled() is false).
  explicit StaticFiles(const std::string& root);

  bool enabled() const { return !root_.empty(); }

  // The answer for a GET of the decoded request path ("/", "/js/main.js"); nullopt when no
  // servable file is there (the caller answers 404).
  std::optional<StaticAnswer> get(std::string_view path, std::string_view if_none_match) const;

 private:
  std::filesystem::path root_;  // canonical; empty when there is no root
};

}  // namespace bikestab::server
