#pragma once
// One shared-memory area: an anonymous memfd whose size is sealed (F_SEAL_SHRINK |
// F_SEAL_GROW: nobody, root included, can truncate or grow it, so a mapping of it never
// faults), mapped with Boost.Interprocess (file_mapping on /proc/self/fd/N + mapped_region).
#include <cstddef>
#include <memory>
#include <string>

#include "archi/protocol/unique_fd.hpp"

namespace archi {

/// A mapping of an area's descriptor, read-only or read-write, unmapped with the object.
class AreaMapping {
 public:
  /// Maps `size` bytes of `fd`. Throws ProtocolError saying what failed.
  static AreaMapping map(int fd, std::size_t size, bool writable);
  AreaMapping(AreaMapping&&) noexcept;
  AreaMapping& operator=(AreaMapping&&) noexcept;
  ~AreaMapping();

  void* address() const;
  std::size_t size() const;

 private:
  struct Region;  // boost::interprocess::mapped_region
  explicit AreaMapping(std::unique_ptr<Region> region);
  std::unique_ptr<Region> region_;
};

/// The core's side of one area: creates the memfd, sizes and seals it, maps it read-write.
class SealedArea {
 public:
  /// A zero-filled area of `size` bytes named `name` (shown in /proc/PID/fd), its size
  /// sealed, mapped read-write. Throws ProtocolError.
  static SealedArea create(const std::string& name, std::size_t size);

  /// After this, nobody can map it writable or write() to it (F_SEAL_FUTURE_WRITE); the
  /// mapping made by create() stays writable. Throws ProtocolError.
  void forbid_other_writers();
  /// No more seals can be added or removed (F_SEAL_SEAL). Throws ProtocolError.
  void freeze_seals();

  void* address() const { return mapping_.address(); }
  int fd() const { return fd_.get(); }
  /// A new read-only descriptor of the area (/proc/self/fd/N reopened O_RDONLY).
  UniqueFd reopen_read_only() const;

 private:
  SealedArea(UniqueFd fd, AreaMapping mapping) : fd_(std::move(fd)), mapping_(std::move(mapping)) {}
  UniqueFd fd_;
  AreaMapping mapping_;
};

}  // namespace archi
