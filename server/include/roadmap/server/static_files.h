// The viewer's static files (docs/spec.md 10.6): the files directly under the web directory and the three.js
// modules it imports from web/node_modules/three (build/ and examples/jsm/). Nothing else is served:
// no dot files, no "..", no symlink that leaves the web directory, no other package.
#pragma once

#include <optional>
#include <string>

namespace roadmap::server {

struct StaticFile {
  std::string body;
  std::string content_type;
};

class StaticFiles {
 public:
  // `web_dir` empty or missing: nothing is served (the viewer is not installed).
  explicit StaticFiles(const std::string& web_dir);

  bool enabled() const { return !root_.empty(); }
  const std::string& root() const { return root_; }

  // The file's canonical path for a decoded URL path ("/" is index.html), or nullopt if that path is
  // not served. Thread-safe.
  std::optional<std::string> resolve(const std::string& url_path) const;
  // The file itself; reads it on every call, so edits show without a restart. Thread-safe.
  std::optional<StaticFile> find(const std::string& url_path) const;

 private:
  std::string root_;  // canonical path of the web directory, no trailing slash
};

// The web directory used without --web: next to the executable (build tree or install prefix),
// else the source tree's web/ recorded at compile time; empty if none exists.
std::string defaultWebDir(const char* argv0);

}  // namespace roadmap::server
