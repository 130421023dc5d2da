// Base64 (RFC 4648, with padding) for data: URIs, so that a report carries its images and video.
#pragma once

#include <string>

namespace kinefit::internal {

std::string base64Encode(const std::string& bytes);

}  // namespace kinefit::internal
