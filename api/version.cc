#include "api/version.h"

#ifndef ROTORDEM_VERSION_STRING
#error "ROTORDEM_VERSION_STRING must be defined by the build (api/CMakeLists.txt)"
#endif

namespace rotordem::api {

std::string_view rotordem_version() { return ROTORDEM_VERSION_STRING; }

}  // namespace rotordem::api
