// Standard base64 (RFC 4648, '+' and '/', '=' padding optional), strict: any other byte is refused.
#pragma once

#include <optional>
#include <string>

namespace roadmap {

std::optional<std::string> decodeBase64(const std::string& text);

}  // namespace roadmap
