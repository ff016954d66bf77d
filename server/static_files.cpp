#include "roadmap/server/static_files.h"

#include <sys/stat.h>
#include <unistd.h>
#include <cctype>
#include <climits>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace roadmap::server {
namespace {

struct ContentType {
  const char* extension;
  const char* type;
};
constexpr ContentType kTypes[] = {{".html", "text/html; charset=utf-8"},
                                  {".js", "text/javascript; charset=utf-8"},
                                  {".css", "text/css; charset=utf-8"},
                                  {".png", "image/png"},
                                  {".svg", "image/svg+xml"},
                                  {".ico", "image/x-icon"}};

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
bool startsWith(const std::string& s, const std::string& head) { return s.compare(0, head.size(), head) == 0; }

const char* contentType(const std::string& path) {
  for (const ContentType& t : kTypes)
    if (endsWith(path, t.extension)) return t.type;
  return nullptr;
}

// Splits "/a/b.js" into {"a", "b.js"}; nullopt unless every segment is plain: letters, digits, '.', '_',
// '-', not starting with '.' (so neither "..", nor dot files, nor empty segments pass).
std::optional<std::vector<std::string>> plainSegments(const std::string& url_path) {
  if (url_path.empty() || url_path[0] != '/') return std::nullopt;
  std::vector<std::string> segments;
  size_t begin = 1;
  while (begin <= url_path.size()) {
    size_t end = url_path.find('/', begin);
    if (end == std::string::npos) end = url_path.size();
    std::string seg = url_path.substr(begin, end - begin);
    if (seg.empty() || seg[0] == '.') return std::nullopt;
    for (char c : seg)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return std::nullopt;
    segments.push_back(seg);
    begin = end + 1;
  }
  return segments;
}

// Top-level files of the web directory, and the JavaScript modules of three.js.
bool allowed(const std::vector<std::string>& segs, const std::string& joined) {
  if (segs.size() == 1) return contentType(joined) != nullptr;
  if (!endsWith(joined, ".js")) return false;
  return (segs.size() == 4 && startsWith(joined, "node_modules/three/build/")) ||
         (segs.size() >= 5 && startsWith(joined, "node_modules/three/examples/jsm/"));
}

std::string canonical(const std::string& path) {
  char buf[PATH_MAX];
  return realpath(path.c_str(), buf) ? std::string(buf) : std::string();
}

bool isDirectory(const std::string& path) {
  struct stat st {};
  return !path.empty() && stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

}  // namespace

StaticFiles::StaticFiles(const std::string& web_dir) {
  if (!web_dir.empty() && isDirectory(web_dir)) root_ = canonical(web_dir);
}

std::optional<std::string> StaticFiles::resolve(const std::string& url_path) const {
  if (root_.empty()) return std::nullopt;
  auto segs = plainSegments(url_path == "/" ? "/index.html" : url_path);
  if (!segs) return std::nullopt;
  std::string joined;
  for (const std::string& s : *segs) joined += (joined.empty() ? "" : "/") + s;
  if (!allowed(*segs, joined)) return std::nullopt;
  // A symlink inside the web directory must not lead out of it.
  std::string real = canonical(root_ + "/" + joined);
  if (real.empty() || !startsWith(real, root_ + "/")) return std::nullopt;
  struct stat st {};
  if (stat(real.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return real;
}

std::optional<StaticFile> StaticFiles::find(const std::string& url_path) const {
  std::optional<std::string> real = resolve(url_path);
  if (!real) return std::nullopt;
  std::ifstream in(*real, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream body;
  body << in.rdbuf();
  // The type follows the name asked for (allowed() has checked its extension), not the symlink target's.
  return StaticFile{body.str(), contentType(url_path == "/" ? "/index.html" : url_path)};
}

std::string defaultWebDir(const char* argv0) {
  std::vector<std::string> candidates;
  std::string exe = canonical("/proc/self/exe");
  if (exe.empty() && argv0) exe = canonical(argv0);
  if (!exe.empty()) {
    std::string dir = exe.substr(0, exe.rfind('/'));
    candidates.push_back(dir + "/../share/continuum-roadmap/web");  // installed: PREFIX/bin and PREFIX/share
  }
#ifdef ROADMAP_SOURCE_WEB_DIR
  candidates.push_back(ROADMAP_SOURCE_WEB_DIR);  // the source tree this binary was built from
#endif
  for (const std::string& c : candidates)
    if (isDirectory(c) && access((c + "/index.html").c_str(), R_OK) == 0) return canonical(c);
  return "";
}

}  // namespace roadmap::server
