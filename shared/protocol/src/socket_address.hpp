#pragma once
// An AF_UNIX address for an abstract name (its first byte NUL), as bind and connect take it.
#include <sys/socket.h>
#include <sys/un.h>

#include <cstddef>
#include <cstring>
#include <string>

#include "archi/protocol/protocol_error.hpp"

namespace archi {

class SocketAddress {
 public:
  explicit SocketAddress(const std::string& abstract_name) {
    if (abstract_name.size() > sizeof address_.sun_path)
      throw ProtocolError("machine name too long for a socket name (" +
                          std::to_string(abstract_name.size()) + " bytes)");
    address_.sun_family = AF_UNIX;
    std::memcpy(address_.sun_path, abstract_name.data(), abstract_name.size());
    length_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + abstract_name.size());
  }
  const sockaddr* get() const { return reinterpret_cast<const sockaddr*>(&address_); }
  socklen_t length() const { return length_; }

 private:
  sockaddr_un address_{};
  socklen_t length_ = 0;
};

}  // namespace archi
