// The HTTP status of each error code: the one place where the engine's codes meet HTTP.
#pragma once

#include "roadmap/api/error.h"

namespace roadmap::server {

int httpStatus(ErrorCode code);

}  // namespace roadmap::server
