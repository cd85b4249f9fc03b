// The Beast message types of the server, and FileRangeBody: a body that streams a byte range of
// a file in 64 KiB reads (a download is never loaded into memory; Beast's file_body has no
// ranges).
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/optional.hpp>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>

namespace rotordem::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

struct FileRangeBody {
  struct value_type {
    beast::file file;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
  };

  static std::uint64_t size(const value_type& body) { return body.length; }

  class writer {
   public:
    using const_buffers_type = net::const_buffer;

    template <bool isRequest, class Fields>
    writer(http::header<isRequest, Fields>& /*header*/, value_type& body) : body_(body) {}

    void init(beast::error_code& ec) {
      remain_ = body_.length;
      body_.file.seek(body_.offset, ec);
    }

    boost::optional<std::pair<const_buffers_type, bool>> get(beast::error_code& ec) {
      if (remain_ == 0) {
        ec = {};
        return boost::none;
      }
      const std::size_t amount =
          remain_ < sizeof buffer_ ? static_cast<std::size_t>(remain_) : sizeof buffer_;
      const std::size_t n = body_.file.read(buffer_, amount, ec);
      if (ec) return boost::none;
      if (n == 0) {  // the file shrank under us: never send fewer bytes than announced
        ec = http::error::short_read;
        return boost::none;
      }
      remain_ -= n;
      return {{const_buffers_type(buffer_, n), remain_ > 0}};
    }

   private:
    value_type& body_;
    std::uint64_t remain_ = 0;
    char buffer_[65536];
  };
};

using Request = http::request<http::string_body>;
using StringResponse = http::response<http::string_body>;
using FileResponse = http::response<FileRangeBody>;

// What the router answers: a message and the route template it matched (for the metrics).
struct Reply {
  std::variant<StringResponse, FileResponse> message;
  std::string route;

  unsigned status() const {
    return std::visit([](const auto& m) { return m.result_int(); }, message);
  }
  bool keep_alive() const {
    return std::visit([](const auto& m) { return m.keep_alive(); }, message);
  }
};

}  // namespace rotordem::server
