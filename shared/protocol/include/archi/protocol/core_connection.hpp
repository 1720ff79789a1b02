#pragma once
// A client's side of the transport: connects to the core's socket on machine `name`,
// checks its hello, maps the two areas it hands over (the core area read-only, the command
// area read-write) and keeps the connection open for its lifetime: the connection is this
// client's identity (its token) and tells it at once when the core is gone.
#include <cstdint>
#include <memory>
#include <string>

#include "archi/protocol/layout.hpp"
#include "archi/protocol/protocol_error.hpp"

namespace archi {

class CoreConnection {
 public:
  /// Throws ProtocolError saying which: no core ("start archi-rtcore"), something that is not
  /// an ARCHI core holding the name, another protocol version (both named), another layout
  /// size (both named), refused (not in the core's group: which group to join), or a core
  /// that has not started its loop within 2 s.
  static std::unique_ptr<CoreConnection> open(const std::string& name);
  ~CoreConnection();
  CoreConnection(const CoreConnection&) = delete;
  CoreConnection& operator=(const CoreConnection&) = delete;

  const CoreArea& core() const { return *core_; }
  CommandArea& command() const { return *command_; }
  std::uint64_t token() const { return token_; }
  int core_pid() const { return core_pid_; }
  /// The core's end of the connection is still open (false once the core process is gone).
  bool open_now() const;

  struct Mappings;

 private:
  CoreConnection() = default;
  int fd_ = -1;
  std::unique_ptr<Mappings> mappings_;
  const CoreArea* core_ = nullptr;
  CommandArea* command_ = nullptr;
  std::uint64_t token_ = 0;
  int core_pid_ = 0;
};

}  // namespace archi
