#include "roadmap/server/http_status.h"

namespace roadmap::server {

int httpStatus(ErrorCode code) {
  switch (code) {
    case ErrorCode::MalformedJson:
    case ErrorCode::NestingTooDeep:
    case ErrorCode::InvalidField:
    case ErrorCode::MissingField:
    case ErrorCode::UnknownField:
    case ErrorCode::TooManyObstacles:
    case ErrorCode::TooManyPoints:
    case ErrorCode::InvalidUtf8:
    case ErrorCode::NulInBody:
    case ErrorCode::DuplicateKey:
    case ErrorCode::BatchTooLarge:
    case ErrorCode::InvalidSceneName:
    case ErrorCode::InvalidPath:
    case ErrorCode::InvalidHeader:
    case ErrorCode::BadRequest:
      return 400;
    case ErrorCode::Unauthorized:
      return 401;
    case ErrorCode::Forbidden:
      return 403;
    case ErrorCode::NotFound:
    case ErrorCode::SceneNotFound:
    case ErrorCode::RobotNotFound:
      return 404;
    case ErrorCode::MethodNotAllowed:
      return 405;
    case ErrorCode::LengthRequired:
      return 411;
    case ErrorCode::PayloadTooLarge:
    case ErrorCode::SceneTooLarge:
      return 413;
    case ErrorCode::UnsupportedMediaType:
    case ErrorCode::UnsupportedContentEncoding:
      return 415;
    case ErrorCode::UnknownConfiguration:
    case ErrorCode::ConfigurationNotOnRobot:
    case ErrorCode::StartConfigurationRequired:
      return 422;
    case ErrorCode::Overloaded:
    case ErrorCode::NotReady:
    case ErrorCode::RobotUnready:
      return 503;
    case ErrorCode::DeadlineExceeded:
      return 504;
    case ErrorCode::StoreDamaged:
    case ErrorCode::Internal:
      return 500;
  }
  return 500;
}

}  // namespace roadmap::server
