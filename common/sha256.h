// Content hashes (SHA-256, from OpenSSL's libcrypto) as lowercase hex.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace cfid {
std::string sha256_hex(const void* data, size_t size);
inline std::string sha256_hex(std::string_view s) { return sha256_hex(s.data(), s.size()); }
}  // namespace cfid
