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
  // Well-formed, but not answerable on this roadmap.
  UnknownConfiguration,
  ConfigurationNotOnRobot,
  StartConfigurationRequired,
  DeadlineExceeded,
  // Raised by the transport (the server), named here so that every code has one spelling.
  InvalidHeader,
  BadRequest,
  NotFound,
  MethodNotAllowed,
  LengthRequired,
  PayloadTooLarge,
  UnsupportedMediaType,
  UnsupportedContentEncoding,
  Overloaded,
  NotReady,
  Internal,
};

// The code's name on the wire, e.g. "invalid_field".
const char* errorCodeName(ErrorCode code);

// A request that cannot be answered; the message names the field or the reason.
struct RequestError : std::runtime_error {
  RequestError(ErrorCode code, const std::string& message) : std::runtime_error(message), code(code) {}
  ErrorCode code;
};

// {"error": {"code", "message"}}
nlohmann::json errorBody(ErrorCode code, const std::string& message);

}  // namespace roadmap
