// The OpenAPI document of the HTTP API, generated at build time by scripts/openapi.py from schema/http/.
#pragma once

#include <string>

namespace roadmap::server {
const std::string& openApiDocument();
}
