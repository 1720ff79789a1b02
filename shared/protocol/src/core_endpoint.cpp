#include "archi/protocol/core_endpoint.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <system_error>
#include <thread>
#include <vector>

#include "archi/protocol/core_hello.hpp"
#include "archi/protocol/sealed_area.hpp"
#include "socket_address.hpp"

namespace archi {

namespace {

std::string group_name(gid_t gid) {
  std::vector<char> buffer(4096);
  group g{};
  group* found = nullptr;
  if (getgrgid_r(gid, &g, buffer.data(), buffer.size(), &found) == 0 && found)
    return found->gr_name;
  return std::to_string(gid);
}

/// Whether the peer is root, this process's user, or in this process's effective group.
bool may_command(int fd, const ucred& peer) {
  if (peer.uid == 0 || peer.uid == geteuid() || peer.gid == getegid()) return true;
  std::vector<gid_t> groups(64);
  for (int attempt = 0; attempt < 4; ++attempt) {
    socklen_t length = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &length) == 0) {
      groups.resize(length / sizeof(gid_t));
      for (gid_t g : groups)
        if (g == getegid()) return true;
      return false;
    }
    if (errno != ERANGE) return false;
    groups.resize(length / sizeof(gid_t) + 16);
  }
  return false;
}

struct Connection {
  UniqueFd fd;
  std::uint64_t token = 0;
  std::size_t entry = 0;  ///< index in the ConnectionTable
};

}  // namespace

struct CoreEndpoint::State {
  UniqueFd listener;
  UniqueFd stop;  ///< eventfd: the destructor wakes the acceptor with it
  SealedArea core_area;
  SealedArea command_area;
  UniqueFd core_area_read_only;
  std::string name;
  std::vector<Connection> connections;
  std::uint64_t next_token = 1;
  std::thread acceptor;

  CoreArea& core() { return *static_cast<CoreArea*>(core_area.address()); }
  CommandArea& command() { return *static_cast<CommandArea*>(command_area.address()); }

  void serve();
  void admit(UniqueFd fd);
  void close_connection(std::size_t i);
};

namespace {

void log_line(const std::string& text) {
  const std::string line = "archi-rtcore: " + text + "\n";
  if (::write(STDERR_FILENO, line.data(), line.size()) < 0) {
    // Nowhere to say it.
  }
}

bool send_hello(int fd, const CoreHello& hello, const int* fds, int count) {
  iovec io{const_cast<CoreHello*>(&hello), sizeof hello};
  msghdr msg{};
  msg.msg_iov = &io;
  msg.msg_iovlen = 1;
  alignas(cmsghdr) char control[CMSG_SPACE(2 * sizeof(int))] = {};
  if (count > 0) {
    msg.msg_control = control;
    msg.msg_controllen = CMSG_SPACE(static_cast<std::size_t>(count) * sizeof(int));
    cmsghdr* c = CMSG_FIRSTHDR(&msg);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(static_cast<std::size_t>(count) * sizeof(int));
    std::memcpy(CMSG_DATA(c), fds, static_cast<std::size_t>(count) * sizeof(int));
  }
  return sendmsg(fd, &msg, MSG_DONTWAIT | MSG_NOSIGNAL) == static_cast<ssize_t>(sizeof hello);
}

}  // namespace

void CoreEndpoint::State::admit(UniqueFd fd) {
  CoreHello hello;
  hello.protocol_version = kProtocolVersion;
  hello.core_area_size = sizeof(CoreArea);
  hello.command_area_size = sizeof(CommandArea);
  hello.core_pid = getpid();
  ucred peer{};
  socklen_t length = sizeof peer;
  if (getsockopt(fd.get(), SOL_SOCKET, SO_PEERCRED, &peer, &length) != 0) return;
  if (!may_command(fd.get(), peer)) {
    const std::string group = group_name(getegid());
    const std::string why = "user " + std::to_string(peer.uid) +
                            " may not use the ARCHI core on machine '" + name +
                            "': only members of group '" + group +
                            "' may; ask an administrator to add you (sudo usermod -aG " + group +
                            " USER), then log in again";
    hello.refused = 1;
    copy_text(hello.text, why);
    send_hello(fd.get(), hello, nullptr, 0);
    log_line("refused client pid " + std::to_string(peer.pid) + " (uid " +
             std::to_string(peer.uid) + "): not root, not uid " + std::to_string(geteuid()) +
             ", not in group '" + group + "'");
    return;
  }
  CoreArea& area = core();
  std::size_t entry = kMaxConnections;
  for (std::size_t i = 0; i < kMaxConnections; ++i)
    if (area.connections.token[i].load(std::memory_order_relaxed) == 0) {
      entry = i;
      break;
    }
  if (entry == kMaxConnections) {
    hello.refused = 1;
    copy_text(hello.text, "the core on machine '" + name + "' already serves " +
                              std::to_string(kMaxConnections) + " clients: close some first");
    send_hello(fd.get(), hello, nullptr, 0);
    return;
  }
  hello.token = next_token++;
  // The entry first: the client finds its own connection open as soon as it has its token.
  area.connections.pid[entry].store(peer.pid, std::memory_order_release);
  area.connections.token[entry].store(hello.token, std::memory_order_release);
  const int fds[2] = {core_area_read_only.get(), command_area.fd()};
  if (!send_hello(fd.get(), hello, fds, 2)) {
    area.connections.token[entry].store(0, std::memory_order_release);
    return;
  }
  connections.push_back(Connection{std::move(fd), hello.token, entry});
}

void CoreEndpoint::State::close_connection(std::size_t i) {
  core().connections.token[connections[i].entry].store(0, std::memory_order_release);
  core().connections.pid[connections[i].entry].store(0, std::memory_order_release);
  connections.erase(connections.begin() + static_cast<std::ptrdiff_t>(i));
}

void CoreEndpoint::State::serve() {
  std::vector<pollfd> polled;
  for (;;) {
    polled.clear();
    polled.push_back({stop.get(), POLLIN, 0});
    polled.push_back({listener.get(), POLLIN, 0});
    for (const Connection& c : connections) polled.push_back({c.fd.get(), POLLIN, 0});
    if (poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) continue;
      log_line(std::string("the acceptor stops: poll: ") + std::generic_category().message(errno));
      return;
    }
    if (polled[0].revents) return;
    // Connections first (indices shift as they close), newest last.
    for (std::size_t i = polled.size(); i-- > 2;) {
      if (!polled[i].revents) continue;
      const std::size_t c = i - 2;
      char discard[256];
      const ssize_t n = recv(connections[c].fd.get(), discard, sizeof discard, MSG_DONTWAIT);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR) ||
          (polled[i].revents & (POLLHUP | POLLERR)))
        close_connection(c);
      // Anything a client sends is ignored: everything goes through the areas.
    }
    if (polled[1].revents & POLLIN) {
      for (;;) {
        UniqueFd fd(accept4(listener.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
        if (!fd) break;
        admit(std::move(fd));
      }
    }
  }
}

namespace {

std::string process_name(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
  std::string comm;
  std::getline(in, comm);
  return comm;
}

/// Who holds the name: its pid (through a connection and SO_PEERCRED) and what it answered.
struct NameHolder {
  int pid = 0;
  ssize_t answered = 0;  ///< bytes of its hello; 0 or less: it answered nothing
  CoreHello hello{};
};

NameHolder probe_holder(const std::string& name) {
  NameHolder holder;
  UniqueFd probe(socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  const SocketAddress address(core_socket_name(name));
  if (probe && connect(probe.get(), address.get(), address.length()) == 0) {
    ucred peer{};
    socklen_t length = sizeof peer;
    if (getsockopt(probe.get(), SOL_SOCKET, SO_PEERCRED, &peer, &length) == 0)
      holder.pid = peer.pid;
    pollfd p{probe.get(), POLLIN, 0};
    if (poll(&p, 1, 500) == 1) {
      // MSG_TRUNC: a longer hello of another build; descriptors it sends are closed with the
      // control buffer left out (the kernel discards them).
      holder.answered = recv(probe.get(), &holder.hello, sizeof holder.hello, MSG_DONTWAIT);
    }
  }
  return holder;
}

/// The name is taken: say by whom, whether it is an ARCHI core (its hello), and what to do.
[[noreturn]] void refuse_second_core(const std::string& name, const NameHolder& holder) {
  const std::string where = "machine '" + name + "' (" + core_socket_display_name(name) + ")";
  const int pid = holder.pid;
  if (pid <= 0) {
    throw ProtocolError("another process holds " + where +
                        ": stop it first, or start this core with another --shm-name");
  }
  const bool archi = holder.answered >= 16 && holder.hello.magic == kHelloMagic;
  std::string who;
  if (archi) {
    who = "another archi-rtcore (pid " + std::to_string(pid) + ")";
    if (holder.hello.protocol_version != kProtocolVersion)
      who += " speaking protocol version " + std::to_string(holder.hello.protocol_version) +
             " (this core speaks version " + std::to_string(kProtocolVersion) + ")";
  } else {
    const std::string comm = process_name(pid);
    who = "another process (pid " + std::to_string(pid) + (comm.empty() ? "" : ", '" + comm + "'") +
          "), not an ARCHI core,";
  }
  throw ProtocolError(who + " owns " + where +
                      ": stop it first (systemctl stop archi-rtcore, or kill " +
                      std::to_string(pid) + "), or start this core with another --shm-name");
}

/// How long a holder that answers nothing is given to let go of the name: a killed core's
/// socket stays bound until the kernel has closed all its files, which on a loaded machine
/// takes a while after SIGKILL, and its successor is started at once.
constexpr auto kHolderExitGrace = std::chrono::seconds(2);

}  // namespace

CoreEndpoint::CoreEndpoint(std::string name, std::unique_ptr<State> state)
    : name_(std::move(name)), state_(std::move(state)) {}

std::unique_ptr<CoreEndpoint> CoreEndpoint::open(const std::string& name) {
  UniqueFd listener(socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!listener)
    throw ProtocolError(std::string("cannot create the core's socket: ") +
                        std::generic_category().message(errno));
  const SocketAddress address(core_socket_name(name));
  const auto grace_ends = std::chrono::steady_clock::now() + kHolderExitGrace;
  while (bind(listener.get(), address.get(), address.length()) != 0) {
    if (errno != EADDRINUSE)
      throw ProtocolError("cannot take " + core_socket_display_name(name) + ": " +
                          std::generic_category().message(errno));
    const NameHolder holder = probe_holder(name);
    // A holder that answers (an ARCHI core or not) is alive; one that answers nothing may be
    // a core dying: try again until it has let go or the grace is over.
    if (holder.answered > 0 || std::chrono::steady_clock::now() >= grace_ends)
      refuse_second_core(name, holder);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (listen(listener.get(), 64) != 0)
    throw ProtocolError(std::string("cannot listen on the core's socket: ") +
                        std::generic_category().message(errno));

  SealedArea core_area = SealedArea::create("archi-core-area:" + name, sizeof(CoreArea));
  SealedArea command_area = SealedArea::create("archi-command-area:" + name, sizeof(CommandArea));
  auto* core = new (core_area.address()) CoreArea();
  new (command_area.address()) CommandArea();
  core->header.magic = kProtocolMagic;
  core->header.protocol_version = kProtocolVersion;
  core->header.core_pid = getpid();
  core->header.core_area_size = sizeof(CoreArea);
  core->header.command_area_size = sizeof(CommandArea);
  core_area.forbid_other_writers();
  core_area.freeze_seals();
  command_area.freeze_seals();
  UniqueFd read_only = core_area.reopen_read_only();
  UniqueFd stop(eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
  if (!stop)
    throw ProtocolError(std::string("cannot create an eventfd: ") +
                        std::generic_category().message(errno));

  auto state = std::unique_ptr<State>(new State{std::move(listener),
                                                std::move(stop),
                                                std::move(core_area),
                                                std::move(command_area),
                                                std::move(read_only),
                                                name,
                                                {},
                                                1,
                                                {}});
  State* s = state.get();
  s->acceptor = std::thread([s] { s->serve(); });
  return std::unique_ptr<CoreEndpoint>(new CoreEndpoint(name, std::move(state)));
}

CoreEndpoint::~CoreEndpoint() {
  const std::uint64_t one = 1;
  if (::write(state_->stop.get(), &one, sizeof one) < 0) {
    // An eventfd write cannot fail here; the join below would hang if it did.
  }
  if (state_->acceptor.joinable()) state_->acceptor.join();
}

SharedAreas CoreEndpoint::areas() { return SharedAreas{state_->core(), state_->command()}; }

}  // namespace archi
