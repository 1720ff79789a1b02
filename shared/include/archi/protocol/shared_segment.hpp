#pragma once
// The named shared-memory segment holding a SharedLayout: created (and removed) by the core,
// opened and checked by clients. Boost.Interprocess shared_memory_object + mapped_region.
#include <memory>
#include <string>

#include "archi/protocol/layout.hpp"
#include "archi/protocol/protocol_error.hpp"

namespace archi {

/// Whether a process exists and is not a zombie (kill(pid, 0) is not ESRCH, /proc not 'Z').
bool process_alive(int pid) noexcept;

class SharedSegment {
 public:
  /// The core's side. Creates segment `name` for this process. A segment of that name left by
  /// a dead core is removed and replaced (`note` says so); one whose owner lives, or one that
  /// is not an ARCHI segment, makes it throw ProtocolError saying which process or what to do.
  static std::unique_ptr<SharedSegment> create(const std::string& name, std::string& note);

  /// A client's side. Opens segment `name` and checks it: exists, ARCHI magic, same protocol
  /// version, same layout size, owner alive, initialised. Throws ProtocolError naming what is
  /// wrong (both versions for a mismatch).
  static std::unique_ptr<SharedSegment> open(const std::string& name);

  ~SharedSegment();  ///< the owner removes the name, if the segment is still its own
  SharedSegment(const SharedSegment&) = delete;
  SharedSegment& operator=(const SharedSegment&) = delete;

  SharedLayout& layout() { return *layout_; }
  const SharedLayout& layout() const { return *layout_; }
  const std::string& name() const { return name_; }

  struct Mapping;  // the Boost objects

 private:
  SharedSegment(std::string name, std::unique_ptr<Mapping> mapping, bool owner);

  std::string name_;
  std::unique_ptr<Mapping> mapping_;
  SharedLayout* layout_ = nullptr;
  bool owner_ = false;
};

}  // namespace archi
