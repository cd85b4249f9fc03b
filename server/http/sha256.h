// SHA-256 (FIPS 180-4) of a byte string, for the API tokens file: a token is stored as the hex
// digest of its bytes, so the file (or a backup of it) does not reveal the tokens. A token is
// 256 random bits (`rotordem token-hash --generate`), so a fast unsalted hash is enough: there
// is no dictionary to try. Small and dependency-free (the server needs no crypto library).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace rotordem::server {

std::array<std::uint8_t, 32> sha256(std::string_view bytes);
std::string sha256_hex(std::string_view bytes);  // 64 lowercase hex digits

}  // namespace rotordem::server
