// Access control (docs/http.md "Access control"): bearer tokens from a file, each naming its client and
// its scopes. Tokens are compared in constant time and never written to a log or an answer.
#pragma once

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace roadmap::server {

enum Scope : unsigned { kRead = 1, kWrite = 2 };

struct TokenEntry {
  std::string token;
  std::string client;  // a name like a robot's (isValidRobotName)
  unsigned scopes = 0;
};

struct TokenTable {
  std::vector<TokenEntry> entries;
  std::vector<std::string> clients;  // distinct, sorted
  std::vector<std::string> writers;  // the clients holding a token with the write scope, sorted
};

// A token file that cannot be used; the message names the file, the line and what is wrong, never a token.
struct TokenFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Lines "TOKEN CLIENT SCOPES" (SCOPES: read, write, comma-separated); '#' starts a comment, blank lines are
// ignored. `where` names the file in messages.
TokenTable parseTokenFile(const std::string& text, const std::string& where);
TokenTable loadTokenFile(const std::string& path);

// Whether a == b, in a time that depends only on the length of `presented`: no exit at the first
// differing byte.
bool constantTimeEqual(std::string_view expected, std::string_view presented);

struct AccessDecision {
  int status = 200;    // 200, 401 or 403
  std::string client;  // the token's client when status is 200
  std::string message;
};

class AccessControl {
 public:
  // Off: every request is allowed as client "".
  AccessControl() = default;
  // On: reads `path` (throws TokenFileError). Each client that may write gets a share of the scene budget
  // of at least one scene: a file naming more than `max_writers` of them is refused.
  AccessControl(std::string path, size_t max_writers);

  bool enabled() const { return !path_.empty(); }
  // What a request with these Authorization header values may do with `needed` (a Scope).
  AccessDecision check(const std::vector<std::string>& authorization, unsigned needed) const;
  // Reads the file again; a file that cannot be used keeps the tokens in force. Returns what happened.
  std::string reload();
  // "access control: off (...)" or the counts loaded, for the start-up log.
  std::string describe() const;
  std::shared_ptr<const TokenTable> table() const;
  const std::string& path() const { return path_; }

 private:
  std::shared_ptr<const TokenTable> load() const;
  std::string path_;
  size_t max_writers_ = 0;
  mutable std::mutex mu_;
  std::shared_ptr<const TokenTable> table_ = std::make_shared<TokenTable>();
};

}  // namespace roadmap::server
