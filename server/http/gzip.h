// gzip Content-Encoding (RFC 9110 §8.4.1.3) with zlib: JSON compresses 3-10x, which is what a
// dashboard polling results over a lab network needs most.
#pragma once

#include <string>
#include <string_view>

namespace rotordem::server {

// Bodies below this size go uncompressed (the gzip header and trailer would outweigh the gain).
inline constexpr std::size_t kGzipMinBytes = 1024;

// True when an Accept-Encoding header value accepts gzip (or x-gzip, or *) with a non-zero q.
bool accepts_gzip(std::string_view accept_encoding);

// zlib levels: stored result documents are compressed once by a worker (level 6, zlib's
// default); responses compressed on a request thread use level 1 (about 3x faster, a few per
// cent larger on this JSON).
inline constexpr int kGzipLevelStored = 6;
inline constexpr int kGzipLevelResponse = 1;

// The gzip member of `bytes` (zlib's deflate). Throws std::runtime_error on failure.
std::string gzip_compress(std::string_view bytes, int level = kGzipLevelStored);

// The entity tag of the gzip-encoded form of a representation whose tag is `etag` ("..."):
// a strong tag must differ between the encodings of one resource.
std::string gzip_etag(std::string_view etag);

}  // namespace rotordem::server
