// One line per server event on stderr (the container's log), prefixed with the UTC time.
#pragma once

#include <string_view>

namespace rotordem::server {

void log_line(std::string_view message);
// The program named after the time ("rotordem serve" unless set; `rotordem worker` sets its own).
void set_log_program(const char* program);

}  // namespace rotordem::server
