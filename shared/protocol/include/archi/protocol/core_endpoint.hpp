#pragma once
// The core's side of the transport: ownership of machine `name` and the hand-over of the
// shared memory to clients.
//
// Ownership is the kernel's: the core binds the abstract AF_UNIX socket
// "\0archi-rtcore/<name>" (core_hello.hpp) for its whole lifetime. Nothing in the file system
// can be removed to steal it, a second core's bind fails, and the kernel releases it when the
// core dies, even by SIGKILL, so a successor starts at once.
//
// The areas (layout.hpp) are two sealed memfds. A non-real-time acceptor thread (never the
// loop) serves each connection: root, the core's own user and members of the core's
// effective group (the `archi` operators in the package) get a hello with a token and the
// two descriptors (the core area read-only); anyone else a refusal saying which group to
// join. It keeps the table of open connections in the core area.
#include <memory>
#include <string>

#include "archi/protocol/layout.hpp"
#include "archi/protocol/protocol_error.hpp"

namespace archi {

class CoreEndpoint {
 public:
  /// Takes machine `name` for this process and starts serving clients. Throws ProtocolError
  /// when another process holds the name (naming its pid and what to do) or when the areas
  /// cannot be made.
  static std::unique_ptr<CoreEndpoint> open(const std::string& name);
  ~CoreEndpoint();  ///< stops the acceptor, closes every connection, releases the name
  CoreEndpoint(const CoreEndpoint&) = delete;
  CoreEndpoint& operator=(const CoreEndpoint&) = delete;

  SharedAreas areas();
  const std::string& name() const { return name_; }

  struct State;  // socket, areas, acceptor thread

 private:
  CoreEndpoint(std::string name, std::unique_ptr<State> state);
  std::string name_;
  std::unique_ptr<State> state_;
};

}  // namespace archi
