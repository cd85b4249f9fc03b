// The rotordem version (the CMake project version), as written into result files.
#pragma once

#include <string_view>

namespace rotordem::api {

std::string_view rotordem_version();

}  // namespace rotordem::api
