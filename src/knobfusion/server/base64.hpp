#pragma once
// base64 for the browser viewer (the rendered view travels as a PNG data URL).
#include <string>

namespace kf::server {

std::string base64_encode(const std::string& bytes);

}  // namespace kf::server
