#include "roadmap/server/access.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "roadmap/model/robot.h"

namespace roadmap::server {

namespace {

constexpr size_t kMinTokenLength = 16, kMaxTokenLength = 512;

// RFC 6750's b64token characters.
bool tokenChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
         std::strchr("-._~+/=", c) != nullptr;
}
bool tokenChars(std::string_view t) {
  return std::all_of(t.begin(), t.end(), [](char c) { return c && tokenChar(c); });
}
bool plainToken(std::string_view t) { return !t.empty() && t.size() <= kMaxTokenLength && tokenChars(t); }

std::vector<std::string> fieldsOf(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

// The scopes of "read,write"; 0 when any is unknown or the list is malformed.
unsigned scopesOf(const std::string& list) {
  unsigned scopes = 0;
  size_t begin = 0;
  for (;;) {
    const size_t comma = list.find(',', begin);
    const std::string s = list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (s == "read")
      scopes |= kRead;
    else if (s == "write")
      scopes |= kWrite;
    else
      return 0;
    if (comma == std::string::npos) return scopes;
    begin = comma + 1;
  }
}

const char* scopeName(unsigned needed) { return needed & kWrite ? "write" : "read"; }

}  // namespace

bool constantTimeEqual(std::string_view expected, std::string_view presented) {
  if (expected.empty()) return presented.empty();
  // Every byte of `presented` is compared with some byte of `expected`; differences accumulate, none ends
  // the loop.
  volatile unsigned char diff = expected.size() != presented.size();
  const size_t n = expected.size();
  for (size_t i = 0; i < presented.size(); ++i)
    diff = diff | static_cast<unsigned char>(expected[i % n] ^ presented[i]);
  return diff == 0;
}

TokenTable parseTokenFile(const std::string& text, const std::string& where) {
  TokenTable table;
  std::istringstream in(text);
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    const auto fail = [&](const std::string& what) {
      throw TokenFileError(where + " line " + std::to_string(number) + ": " + what);
    };
    line = line.substr(0, line.find('#'));  // '#' is no token character
    const std::vector<std::string> f = fieldsOf(line);
    if (f.empty()) continue;
    if (f.size() != 3)
      fail("expected TOKEN CLIENT SCOPES, found " + std::to_string(f.size()) + " field" + (f.size() == 1 ? "" : "s"));
    if (!tokenChars(f[0])) fail("the token holds a character other than A-Z, a-z, 0-9 and - . _ ~ + / =");
    if (f[0].size() < kMinTokenLength)
      fail("the token has " + std::to_string(f[0].size()) + " characters, at least " + std::to_string(kMinTokenLength) +
           " are required");
    if (f[0].size() > kMaxTokenLength)
      fail("the token has more than " + std::to_string(kMaxTokenLength) + " characters");
    if (!isValidRobotName(f[1]))
      fail("the client name is not 1 to 64 of a-z, 0-9, _ and -, starting with a letter or digit");
    const unsigned scopes = scopesOf(f[2]);
    if (!scopes) fail("the scopes are not a comma-separated list of read and write");
    for (const auto& entry : table.entries)
      if (entry.token == f[0]) fail("the same token as an earlier line");
    table.entries.push_back({f[0], f[1], scopes});
    table.clients.push_back(f[1]);
    if (scopes & kWrite) table.writers.push_back(f[1]);
  }
  for (std::vector<std::string>* names : {&table.clients, &table.writers}) {
    std::sort(names->begin(), names->end());
    names->erase(std::unique(names->begin(), names->end()), names->end());
  }
  return table;
}

TokenTable loadTokenFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw TokenFileError("the token file " + path + " is not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw TokenFileError("cannot read the token file " + path + ": " + std::strerror(errno));
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) throw TokenFileError("cannot read the token file " + path);
  return parseTokenFile(text.str(), path);
}

AccessControl::AccessControl(std::string path, size_t max_writers)
    : path_(std::move(path)), max_writers_(max_writers), table_(load()) {}

std::shared_ptr<const TokenTable> AccessControl::load() const {
  auto t = std::make_shared<const TokenTable>(loadTokenFile(path_));
  if (t->writers.size() > max_writers_)
    throw TokenFileError(path_ + ": " + std::to_string(t->writers.size()) +
                         " clients may write, more than --max-scenes " + std::to_string(max_writers_) +
                         " (each has a share of at least one scene)");
  return t;
}

std::shared_ptr<const TokenTable> AccessControl::table() const {
  std::lock_guard<std::mutex> lock(mu_);
  return table_;
}

static std::string counts(const TokenTable& t) {
  return std::to_string(t.entries.size()) + " token" + (t.entries.size() == 1 ? "" : "s") + " of " +
         std::to_string(t.clients.size()) + " client" + (t.clients.size() == 1 ? "" : "s") + " (" +
         std::to_string(t.writers.size()) + " may write)";
}

std::string AccessControl::describe() const {
  if (!enabled()) return "access control: off (no --auth-tokens): every client may read and write every scene";
  const auto t = table();
  return "access control: on, " + counts(*t) + " from " + path_ +
         (t->entries.empty() ? "; the file holds no token, so every request that needs one is refused" : "");
}

std::string AccessControl::reload() {
  if (!enabled()) return describe();
  try {
    auto fresh = load();
    std::lock_guard<std::mutex> lock(mu_);
    table_ = std::move(fresh);
  } catch (const TokenFileError& e) {
    return std::string("access control: the token file was not reloaded, the previous tokens stay in force: ") +
           e.what();
  }
  return describe();
}

AccessDecision AccessControl::check(const std::vector<std::string>& authorization, unsigned needed) const {
  if (!enabled()) return {};
  if (authorization.empty()) return {401, "", "this server requires a token: send Authorization: Bearer TOKEN"};
  if (authorization.size() > 1) return {401, "", "more than one Authorization header"};
  const std::string& value = authorization.front();
  const size_t space = value.find(' ');
  std::string scheme = value.substr(0, space);
  for (char& c : scheme) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const size_t start = space == std::string::npos ? value.size() : value.find_first_not_of(' ', space);
  const std::string_view presented = std::string_view(value).substr(std::min(start, value.size()));
  if (scheme != "bearer" || !plainToken(presented))
    return {401, "", "the Authorization header is not of the form Bearer TOKEN"};
  const auto t = table();
  // Every entry is compared, whichever matches.
  size_t found = t->entries.size();
  for (size_t k = 0; k < t->entries.size(); ++k) {
    const size_t match = constantTimeEqual(t->entries[k].token, presented);
    found = (found & (match - 1)) | (k & (0 - match));
  }
  if (found == t->entries.size()) return {403, "", "the token is not valid on this server"};
  const TokenEntry& e = t->entries[found];
  if ((e.scopes & needed) != needed)
    return {403, "", "the token of client " + e.client + " lacks the " + scopeName(needed) + " scope"};
  return {200, e.client, ""};
}

}  // namespace roadmap::server
