#include "archi/protocol/sealed_area.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <boost/interprocess/exceptions.hpp>
#include <boost/interprocess/file_mapping.hpp>
#include <boost/interprocess/mapped_region.hpp>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "archi/protocol/protocol_error.hpp"

#ifndef F_SEAL_FUTURE_WRITE
#define F_SEAL_FUTURE_WRITE 0x0010  // Linux 5.1
#endif

namespace bip = boost::interprocess;

namespace archi {

namespace {

std::string fd_path(int fd) { return "/proc/self/fd/" + std::to_string(fd); }

std::string errno_text() { return std::generic_category().message(errno); }

}  // namespace

struct AreaMapping::Region {
  bip::mapped_region region;
};

AreaMapping::AreaMapping(std::unique_ptr<Region> region) : region_(std::move(region)) {}
AreaMapping::AreaMapping(AreaMapping&&) noexcept = default;
AreaMapping& AreaMapping::operator=(AreaMapping&&) noexcept = default;
AreaMapping::~AreaMapping() = default;

void* AreaMapping::address() const { return region_->region.get_address(); }
std::size_t AreaMapping::size() const { return region_->region.get_size(); }

AreaMapping AreaMapping::map(int fd, std::size_t size, bool writable) {
  const bip::mode_t mode = writable ? bip::read_write : bip::read_only;
  try {
    // The file_mapping opens the memfd anew through its /proc link; the region outlives it.
    bip::file_mapping file(fd_path(fd).c_str(), mode);
    auto region = std::make_unique<Region>();
    region->region = bip::mapped_region(file, mode, 0, size);
    return AreaMapping(std::move(region));
  } catch (const bip::interprocess_exception& e) {
    throw ProtocolError(std::string("cannot map a shared-memory area ") +
                        (writable ? "read-write" : "read-only") + " (" + std::to_string(size) +
                        " bytes): " + e.what());
  }
}

SealedArea SealedArea::create(const std::string& name, std::size_t size) {
  UniqueFd fd(memfd_create(name.c_str(), MFD_CLOEXEC | MFD_ALLOW_SEALING));
  if (!fd)
    throw ProtocolError("cannot create the shared-memory area " + name +
                        ": memfd_create: " + errno_text());
  if (ftruncate(fd.get(), static_cast<off_t>(size)) != 0) {
    throw ProtocolError("cannot size the shared-memory area " + name + ": " + errno_text());
  }
  if (fcntl(fd.get(), F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW) != 0) {
    throw ProtocolError("cannot seal the size of the shared-memory area " + name + ": " +
                        errno_text());
  }
  AreaMapping mapping = AreaMapping::map(fd.get(), size, true);
  return SealedArea(std::move(fd), std::move(mapping));
}

void SealedArea::forbid_other_writers() {
  if (fcntl(fd_.get(), F_ADD_SEALS, F_SEAL_FUTURE_WRITE) != 0) {
    throw ProtocolError(
        "cannot seal a shared-memory area against writers (F_SEAL_FUTURE_WRITE needs "
        "Linux 5.1 or later): " +
        errno_text());
  }
}

void SealedArea::freeze_seals() {
  if (fcntl(fd_.get(), F_ADD_SEALS, F_SEAL_SEAL) != 0) {
    throw ProtocolError("cannot freeze the seals of a shared-memory area: " + errno_text());
  }
}

UniqueFd SealedArea::reopen_read_only() const {
  UniqueFd ro(::open(fd_path(fd_.get()).c_str(), O_RDONLY | O_CLOEXEC));
  if (!ro) throw ProtocolError("cannot reopen a shared-memory area read-only: " + errno_text());
  return ro;
}

}  // namespace archi
