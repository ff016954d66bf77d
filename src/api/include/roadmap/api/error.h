// The errors a request can end in, as stable codes (docs/http.md lists them). The library
// names them; the server alone maps them to HTTP statuses (server/http_status.cpp).
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace roadmap {

enum class ErrorCode {
  // The request body and its fields.
  MalformedJson,
  NestingTooDeep,
  InvalidField,
  MissingField,
  UnknownField,
  TooManyObstacles,
  TooManyPoints,
  InvalidUtf8,
  NulInBody,
  DuplicateKey,
  BatchTooLarge,
  InvalidSceneName,
  SceneTooLarge,
  // Well-formed, but not answerable on this roadmap.
  UnknownConfiguration,
  ConfigurationNotOnRobot,
  StartConfigurationRequired,
  SceneNotFound,
  DeadlineExceeded,
  // Raised by the transport (the server), named here so that every code has one spelling.
  InvalidHeader,
  InvalidPath,
  BadRequest,
  NotFound,
  MethodNotAllowed,
  LengthRequired,
  PayloadTooLarge,
  UnsupportedMediaType,
  UnsupportedContentEncoding,
  Overloaded,
  NotReady,
  RobotNotFound,
  RobotUnready,
  Unauthorized,  // no token, or a header that is not "Bearer TOKEN"
  Forbidden,     // a token the server does not hold, or without the scope the request needs
  StoreDamaged,
  Internal,
};

// The code's name on the wire, e.g. "invalid_field".
const char* errorCodeName(ErrorCode code);

// The message of a request whose client closed its connection (DeadlineExceeded), with what became of it:
// "the client closed its connection; " + outcome.
inline std::string clientClosedMessage(const char* outcome) {
  return std::string("the client closed its connection; ") + outcome;
}

// A request that cannot be answered; the message names the field or the reason.
struct RequestError : std::runtime_error {
  // A NUL in the message (a key or value of the request that holds \u0000) is written as \u0000: what()
  // is a C string and would end there.
  RequestError(ErrorCode code, const std::string& message) : std::runtime_error(withoutNul(message)), code(code) {}
  ErrorCode code;

  static std::string withoutNul(const std::string& s) {
    if (s.find('\0') == std::string::npos) return s;
    std::string out;
    for (char c : s) out += c == '\0' ? std::string("\\u0000") : std::string(1, c);
    return out;
  }
};

// {"error": {"code", "message"}}
nlohmann::json errorBody(ErrorCode code, const std::string& message);

}  // namespace roadmap
