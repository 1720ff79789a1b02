#pragma once
// A process that is not (or not quite) an ARCHI core holding a core's abstract socket name:
// it answers every connection with the bytes it was given (a garbage message, a hello of
// another version or layout), or with nothing, and keeps the connection open.
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "archi/protocol/core_hello.hpp"

namespace archi::test {

class FakeCore {
 public:
  /// Binds the name of machine `shm` with a socket of `type`; answers each connection with
  /// `answer` (nothing if empty).
  FakeCore(const std::string& shm, std::vector<unsigned char> answer, int type = SOCK_SEQPACKET)
      : answer_(std::move(answer)) {
    listener_ = socket(AF_UNIX, type | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string name = core_socket_name(shm);
    std::memcpy(a.sun_path, name.data(), name.size());
    const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (bind(listener_, reinterpret_cast<sockaddr*>(&a), length) != 0 || listen(listener_, 8) != 0)
      throw std::runtime_error("fake core: cannot bind " + core_socket_display_name(shm));
    stop_ = eventfd(0, EFD_CLOEXEC);
    thread_ = std::thread([this] { serve(); });
  }
  ~FakeCore() {
    const std::uint64_t one = 1;
    if (write(stop_, &one, sizeof one) < 0) std::terminate();
    thread_.join();
    for (int fd : connections_) close(fd);
    close(listener_);
    close(stop_);
  }
  FakeCore(const FakeCore&) = delete;
  FakeCore& operator=(const FakeCore&) = delete;

  /// A hello of this build with some fields changed.
  static std::vector<unsigned char> hello(std::uint32_t version, std::uint64_t core_area_size,
                                          std::size_t bytes = sizeof(CoreHello)) {
    CoreHello h;
    h.protocol_version = version;
    h.core_area_size = core_area_size;
    h.core_pid = getpid();
    std::vector<unsigned char> out(bytes, 0);
    std::memcpy(out.data(), &h, std::min(bytes, sizeof h));
    return out;
  }

 private:
  void serve() {
    for (;;) {
      pollfd p[2] = {{stop_, POLLIN, 0}, {listener_, POLLIN, 0}};
      if (poll(p, 2, -1) < 0) continue;
      if (p[0].revents) return;
      const int fd = accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      if (!answer_.empty() && send(fd, answer_.data(), answer_.size(), MSG_NOSIGNAL) < 0) {
        // The peer went already.
      }
      connections_.push_back(fd);
    }
  }

  std::vector<unsigned char> answer_;
  int listener_ = -1;
  int stop_ = -1;
  std::vector<int> connections_;
  std::thread thread_;
};

}  // namespace archi::test
