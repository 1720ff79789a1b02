#include "archi/protocol/core_connection.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>
#include <vector>

#include "archi/protocol/core_hello.hpp"
#include "archi/protocol/sealed_area.hpp"
#include "socket_address.hpp"

namespace archi {

std::string core_socket_name(const std::string& name) {
  return std::string(1, '\0') + "archi-rtcore/" + name;
}
std::string core_socket_display_name(const std::string& name) { return "@archi-rtcore/" + name; }

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct CoreConnection::Mappings {
  AreaMapping core;
  AreaMapping command;
};

namespace {

constexpr int kHelloTimeout_ms = 2000;

std::string process_label(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
  std::string comm;
  std::getline(in, comm);
  return "pid " + std::to_string(pid) + (comm.empty() ? "" : " '" + comm + "'");
}

struct Received {
  std::vector<unsigned char> bytes;
  std::vector<UniqueFd> fds;
};

Received receive_hello(int fd, const std::string& foreign) {
  pollfd p{fd, POLLIN, 0};
  const int ready = poll(&p, 1, kHelloTimeout_ms);
  if (ready == 0) throw ProtocolError(foreign + " sent no hello within 2 s");
  Received r;
  r.bytes.resize(sizeof(CoreHello) + 1024);
  iovec io{r.bytes.data(), r.bytes.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(8 * sizeof(int))] = {};
  msghdr msg{};
  msg.msg_iov = &io;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = recvmsg(fd, &msg, MSG_CMSG_CLOEXEC | MSG_DONTWAIT);
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_RIGHTS) continue;
    const std::size_t count = (c->cmsg_len - CMSG_LEN(0)) / sizeof(int);
    for (std::size_t i = 0; i < count; ++i) {
      int received = -1;
      std::memcpy(&received, CMSG_DATA(c) + i * sizeof(int), sizeof(int));
      r.fds.emplace_back(received);
    }
  }
  if (n <= 0) throw ProtocolError(foreign + " closed the connection without a hello");
  r.bytes.resize(static_cast<std::size_t>(n));
  return r;
}

std::size_t area_size(int fd) {
  struct stat st {};
  return fstat(fd, &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
}

}  // namespace

CoreConnection::~CoreConnection() {
  mappings_.reset();
  if (fd_ >= 0) ::close(fd_);
}

bool CoreConnection::open_now() const {
  pollfd p{fd_, POLLRDHUP, 0};
  if (poll(&p, 1, 0) < 0) return true;
  return (p.revents & (POLLHUP | POLLERR | POLLRDHUP)) == 0;
}

std::unique_ptr<CoreConnection> CoreConnection::open(const std::string& name) {
  const std::string machine = "machine '" + name + "'";
  const std::string socket_name = core_socket_display_name(name);
  UniqueFd fd(socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  if (!fd)
    throw ProtocolError(std::string("cannot create a socket: ") +
                        std::generic_category().message(errno));
  const timeval limit{2, 0};  // a full backlog must not hang a client
  setsockopt(fd.get(), SOL_SOCKET, SO_SNDTIMEO, &limit, sizeof limit);
  const SocketAddress address(core_socket_name(name));
  if (connect(fd.get(), address.get(), address.length()) != 0) {
    if (errno == ECONNREFUSED || errno == ENOENT) {
      throw ProtocolError("no core on " + machine + ": nothing listens on " + socket_name +
                          "; start archi-rtcore (with --shm-name " + name + ")");
    }
    if (errno == EPROTOTYPE) {
      throw ProtocolError(socket_name +
                          " is held by a process that is not an ARCHI core (a socket of "
                          "another type): check --shm-name");
    }
    throw ProtocolError("cannot connect to the core on " + machine + " (" + socket_name +
                        "): " + std::generic_category().message(errno));
  }
  ucred peer{};
  socklen_t length = sizeof peer;
  getsockopt(fd.get(), SOL_SOCKET, SO_PEERCRED, &peer, &length);
  const std::string foreign =
      "not an ARCHI core: " + process_label(peer.pid) + " holds " + socket_name + " but";
  Received r = receive_hello(fd.get(), foreign);
  CoreHello hello{};
  if (r.bytes.size() < 16 || std::memcmp(r.bytes.data(), &kHelloMagic, sizeof kHelloMagic) != 0) {
    throw ProtocolError(foreign + " answered " + std::to_string(r.bytes.size()) +
                        " bytes that are not an ARCHI hello: check --shm-name");
  }
  std::memcpy(&hello, r.bytes.data(), std::min(r.bytes.size(), sizeof hello));
  if (hello.protocol_version != kProtocolVersion) {
    throw ProtocolError(
        "protocol version mismatch on " + machine + ": the core (" + process_label(peer.pid) +
        ") speaks version " + std::to_string(hello.protocol_version) + ", this client version " +
        std::to_string(kProtocolVersion) + "; run a core and a console from the same build");
  }
  if (hello.hello_size != sizeof(CoreHello) || r.bytes.size() != sizeof(CoreHello)) {
    throw ProtocolError("layout size mismatch on " + machine + ": the core's hello is " +
                        std::to_string(r.bytes.size()) + " bytes, this client's " +
                        std::to_string(sizeof(CoreHello)) +
                        " (same version, different build); rebuild both "
                        "from the same sources");
  }
  hello.text[sizeof hello.text - 1] = '\0';
  if (hello.refused) throw ProtocolError(std::string(hello.message()));
  if (hello.core_area_size != sizeof(CoreArea) || hello.command_area_size != sizeof(CommandArea)) {
    throw ProtocolError("layout size mismatch on " + machine + ": the core's areas are " +
                        std::to_string(hello.core_area_size) + " and " +
                        std::to_string(hello.command_area_size) + " bytes, this client's " +
                        std::to_string(sizeof(CoreArea)) + " and " +
                        std::to_string(sizeof(CommandArea)) +
                        " (same version, different build); rebuild both from the same sources");
  }
  if (r.fds.size() != 2 || area_size(r.fds[0].get()) < sizeof(CoreArea) ||
      area_size(r.fds[1].get()) < sizeof(CommandArea)) {
    throw ProtocolError(foreign + " handed over " + std::to_string(r.fds.size()) +
                        " descriptors instead of the two areas");
  }
  auto connection = std::unique_ptr<CoreConnection>(new CoreConnection());
  connection->mappings_ = std::make_unique<Mappings>(
      Mappings{AreaMapping::map(r.fds[0].get(), sizeof(CoreArea), false),
               AreaMapping::map(r.fds[1].get(), sizeof(CommandArea), true)});
  connection->core_ = static_cast<const CoreArea*>(connection->mappings_->core.address());
  connection->command_ = static_cast<CommandArea*>(connection->mappings_->command.address());
  connection->token_ = hello.token;
  connection->core_pid_ = hello.core_pid;
  connection->fd_ = fd.release();
  const CoreHeader& header = connection->core_->header;
  if (header.magic != kProtocolMagic || header.core_area_size != sizeof(CoreArea)) {
    throw ProtocolError(foreign + " handed over an area that is not an ARCHI core area");
  }
  // A core that has just started publishes `ready` after its first tick.
  const std::int64_t give_up = monotonic_ns() + 2'000'000'000;
  while (header.ready.load(std::memory_order_acquire) == 0) {
    if (!connection->open_now())
      throw ProtocolError("the core on " + machine + " exited while starting");
    if (monotonic_ns() > give_up) {
      throw ProtocolError("the core on " + machine + " (" + process_label(hello.core_pid) +
                          ") has not started its loop within 2 s");
    }
    timespec pause{0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
  return connection;
}

}  // namespace archi
