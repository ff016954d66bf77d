#include "roadmap/api/error.h"

namespace roadmap {

const char* errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::MalformedJson:
      return "malformed_json";
    case ErrorCode::NestingTooDeep:
      return "nesting_too_deep";
    case ErrorCode::InvalidField:
      return "invalid_field";
    case ErrorCode::MissingField:
      return "missing_field";
    case ErrorCode::UnknownField:
      return "unknown_field";
    case ErrorCode::TooManyObstacles:
      return "too_many_obstacles";
    case ErrorCode::TooManyPoints:
      return "too_many_points";
    case ErrorCode::InvalidUtf8:
      return "invalid_utf8";
    case ErrorCode::NulInBody:
      return "nul_in_body";
    case ErrorCode::DuplicateKey:
      return "duplicate_key";
    case ErrorCode::BatchTooLarge:
      return "batch_too_large";
    case ErrorCode::InvalidSceneName:
      return "invalid_scene_name";
    case ErrorCode::SceneTooLarge:
      return "scene_too_large";
    case ErrorCode::SceneNotFound:
      return "scene_not_found";
    case ErrorCode::InvalidPath:
      return "invalid_path";
    case ErrorCode::StoreDamaged:
      return "store_damaged";
    case ErrorCode::UnknownConfiguration:
      return "unknown_configuration";
    case ErrorCode::ConfigurationNotOnRobot:
      return "configuration_not_on_robot";
    case ErrorCode::StartConfigurationRequired:
      return "start_configuration_required";
    case ErrorCode::DeadlineExceeded:
      return "deadline_exceeded";
    case ErrorCode::InvalidHeader:
      return "invalid_header";
    case ErrorCode::BadRequest:
      return "bad_request";
    case ErrorCode::NotFound:
      return "not_found";
    case ErrorCode::MethodNotAllowed:
      return "method_not_allowed";
    case ErrorCode::LengthRequired:
      return "length_required";
    case ErrorCode::PayloadTooLarge:
      return "payload_too_large";
    case ErrorCode::UnsupportedMediaType:
      return "unsupported_media_type";
    case ErrorCode::UnsupportedContentEncoding:
      return "unsupported_content_encoding";
    case ErrorCode::Overloaded:
      return "overloaded";
    case ErrorCode::NotReady:
      return "not_ready";
    case ErrorCode::RobotNotFound:
      return "robot_not_found";
    case ErrorCode::RobotUnready:
      return "robot_unready";
    case ErrorCode::Unauthorized:
      return "unauthorized";
    case ErrorCode::Forbidden:
      return "forbidden";
    case ErrorCode::Internal:
      return "internal";
  }
  return "internal";
}

nlohmann::json errorBody(ErrorCode code, const std::string& message) {
  return {{"error", {{"code", errorCodeName(code)}, {"message", message}}}};
}

}  // namespace roadmap
