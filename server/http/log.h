// One line per server event on stderr (the container's log), prefixed with the UTC time.
#pragma once

#include <string_view>

namespace rotordem::server {

void log_line(std::string_view message);

}  // namespace rotordem::server
