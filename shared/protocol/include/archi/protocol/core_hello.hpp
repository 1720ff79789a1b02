#pragma once
// The first and only message of the core's socket: who answers, and, when it serves the
// client, the two areas' file descriptors (SCM_RIGHTS). The first 16 bytes never change
// between protocol versions, so any two builds can tell each other apart.
#include <cstdint>
#include <string>
#include <string_view>

#include "archi/protocol/wire.hpp"

namespace archi {

inline constexpr std::uint64_t kHelloMagic = 0x4f4c4c4548435241ull;  // "ARCHIHLO" little-endian

struct CoreHello {
  // Frozen across versions.
  std::uint64_t magic = kHelloMagic;
  std::uint32_t protocol_version = 0;
  std::uint32_t hello_size = sizeof(CoreHello);
  // This version's.
  std::uint64_t core_area_size = 0;
  std::uint64_t command_area_size = 0;
  std::int32_t core_pid = 0;
  std::uint32_t refused = 0;  ///< 1: not served (no descriptors), `text` says why and what to do
  std::uint64_t token = 0;    ///< this connection's token: the client's identity as holder
  char text[240] = {};

  std::string_view message() const { return text_of(text); }
};

/// The abstract AF_UNIX name of the core on machine `name` ("\0archi-rtcore/<name>"): held
/// by the kernel for the core's lifetime, released when it dies, never in the file system.
std::string core_socket_name(const std::string& name);
/// The same for messages: "@archi-rtcore/<name>", as `ss -xl` shows it.
std::string core_socket_display_name(const std::string& name);

}  // namespace archi
