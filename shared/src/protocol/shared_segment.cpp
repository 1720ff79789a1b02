#include "archi/protocol/shared_segment.hpp"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <boost/interprocess/exceptions.hpp>
#include <boost/interprocess/mapped_region.hpp>
#include <boost/interprocess/shared_memory_object.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <new>

namespace bip = boost::interprocess;

namespace archi {

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool process_alive(int pid) noexcept {
  if (pid <= 0) return false;
  if (kill(pid, 0) != 0 && errno == ESRCH) return false;
  // A killed core whose parent (a console that started it) has not reaped it yet is a zombie:
  // kill() still finds it, /proc says 'Z'.
  char path[32];
  std::snprintf(path, sizeof path, "/proc/%d/stat", pid);
  std::FILE* f = std::fopen(path, "r");
  if (!f) return true;  // no /proc: trust kill()
  char buffer[256];
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, f);
  std::fclose(f);
  buffer[n] = '\0';
  const char* end_of_name = std::strrchr(buffer, ')');  // "pid (comm) S ..."
  return !(end_of_name && end_of_name[1] == ' ' && end_of_name[2] == 'Z');
}

struct SharedSegment::Mapping {
  bip::shared_memory_object object;
  bip::mapped_region region;
};

namespace {

/// The frozen prefix of any segment: what every version can read.
struct Prefix {
  std::uint64_t magic;
  std::uint32_t protocol_version;
  std::uint32_t reserved;
  std::uint64_t layout_size;
};

std::string where(const std::string& name) { return "shared memory segment '" + name + "'"; }

/// What an existing segment holds, read without trusting its layout.
struct Existing {
  bool readable = false;  ///< at least the frozen prefix
  Prefix prefix{};
  std::int32_t owner_pid = 0;
  std::uint64_t size = 0;
};

Existing inspect(const std::string& name) {
  Existing e;
  bip::shared_memory_object object(bip::open_only, name.c_str(), bip::read_only);
  bip::offset_t size = 0;
  object.get_size(size);
  e.size = static_cast<std::uint64_t>(size);
  if (e.size < sizeof(Prefix)) return e;
  bip::mapped_region region(object, bip::read_only, 0,
                            std::min<std::size_t>(e.size, sizeof(SegmentHeader)));
  std::memcpy(&e.prefix, region.get_address(), sizeof(Prefix));
  e.readable = true;
  if (e.size >= sizeof(SegmentHeader)) {
    std::memcpy(&e.owner_pid,
                static_cast<const char*>(region.get_address()) + offsetof(SegmentHeader, owner_pid),
                sizeof(e.owner_pid));
  }
  return e;
}

}  // namespace

SharedSegment::SharedSegment(std::string name, std::unique_ptr<Mapping> mapping, bool owner)
    : name_(std::move(name)), mapping_(std::move(mapping)), owner_(owner) {
  layout_ = static_cast<SharedLayout*>(mapping_->region.get_address());
}

SharedSegment::~SharedSegment() {
  if (!owner_) return;
  mapping_.reset();
  // Remove the name only if it still names this process's segment, not a successor's.
  try {
    if (inspect(name_).owner_pid == getpid()) bip::shared_memory_object::remove(name_.c_str());
  } catch (const bip::interprocess_exception&) {
    // Already gone.
  }
}

std::unique_ptr<SharedSegment> SharedSegment::create(const std::string& name, std::string& note) {
  note.clear();
  for (int attempt = 0; attempt < 3; ++attempt) {
    try {
      auto mapping = std::make_unique<Mapping>();
      // rw for the owner and its group (the operators); the umask may narrow it further.
      mapping->object = bip::shared_memory_object(bip::create_only, name.c_str(), bip::read_write,
                                                  bip::permissions(0660));
      mapping->object.truncate(static_cast<bip::offset_t>(sizeof(SharedLayout)));
      mapping->region = bip::mapped_region(mapping->object, bip::read_write);
      auto* layout = new (mapping->region.get_address()) SharedLayout();
      layout->header.magic = kProtocolMagic;
      layout->header.protocol_version = kProtocolVersion;
      layout->header.layout_size = sizeof(SharedLayout);
      layout->header.owner_pid = getpid();
      return std::unique_ptr<SharedSegment>(new SharedSegment(name, std::move(mapping), true));
    } catch (const bip::interprocess_exception& ex) {
      if (ex.get_error_code() != bip::already_exists_error) {
        throw ProtocolError("cannot create " + where(name) + ": " + ex.what());
      }
    }
    // Someone's segment is there: a live core, a dead core's leftover, or something else.
    Existing e;
    try {
      e = inspect(name);
    } catch (const bip::interprocess_exception&) {
      continue;  // removed meanwhile: try again
    }
    if (!e.readable || e.prefix.magic != kProtocolMagic) {
      throw ProtocolError(where(name) + " exists but is not an ARCHI segment (" +
                          std::to_string(e.size) +
                          " bytes, no ARCHI magic): choose another --shm-name, or remove "
                          "/dev/shm/" + name + " if you know it is stale");
    }
    if (process_alive(e.owner_pid)) {
      std::string what = "another archi-rtcore (pid " + std::to_string(e.owner_pid) +
                         ") owns " + where(name);
      if (e.prefix.protocol_version != kProtocolVersion) {
        what += " with protocol version " + std::to_string(e.prefix.protocol_version) +
                " (this core speaks version " + std::to_string(kProtocolVersion) + ")";
      }
      throw ProtocolError(what + ": stop it first, or start this one with another --shm-name");
    }
    note = "replaced " + where(name) + " left by core pid " + std::to_string(e.owner_pid) +
           ", which is no longer running";
    bip::shared_memory_object::remove(name.c_str());
  }
  throw ProtocolError("cannot create " + where(name) +
                      ": another process keeps creating it at the same time");
}

std::unique_ptr<SharedSegment> SharedSegment::open(const std::string& name) {
  Existing e;
  try {
    e = inspect(name);
  } catch (const bip::interprocess_exception&) {
    throw ProtocolError("no core: " + where(name) +
                        " does not exist; start archi-rtcore (with --shm-name " + name + ")");
  }
  if (!e.readable || e.prefix.magic != kProtocolMagic) {
    throw ProtocolError(where(name) + " is not an ARCHI segment (" + std::to_string(e.size) +
                        " bytes, no ARCHI magic): check --shm-name");
  }
  if (e.prefix.protocol_version != kProtocolVersion) {
    throw ProtocolError("protocol version mismatch on " + where(name) + ": the core speaks version " +
                        std::to_string(e.prefix.protocol_version) + ", this client version " +
                        std::to_string(kProtocolVersion) +
                        "; run a core and a console from the same build");
  }
  if (e.prefix.layout_size != sizeof(SharedLayout) || e.size < sizeof(SharedLayout)) {
    throw ProtocolError("layout size mismatch on " + where(name) + ": the core's layout is " +
                        std::to_string(e.prefix.layout_size) + " bytes, this client's " +
                        std::to_string(sizeof(SharedLayout)) +
                        " (same version, different build); rebuild both from the same sources");
  }
  if (!process_alive(e.owner_pid)) {
    throw ProtocolError("no core: " + where(name) + " was left by core pid " +
                        std::to_string(e.owner_pid) +
                        ", which is no longer running; start archi-rtcore");
  }
  auto mapping = std::make_unique<Mapping>();
  try {
    mapping->object = bip::shared_memory_object(bip::open_only, name.c_str(), bip::read_write);
    mapping->region = bip::mapped_region(mapping->object, bip::read_write, 0, sizeof(SharedLayout));
  } catch (const bip::interprocess_exception& ex) {
    throw ProtocolError("cannot map " + where(name) + ": " + ex.what());
  }
  auto segment = std::unique_ptr<SharedSegment>(new SharedSegment(name, std::move(mapping), false));
  // A core that has just created the segment publishes `ready` after its first status.
  const std::int64_t give_up = monotonic_ns() + 2'000'000'000;
  while (segment->layout().header.ready.load(std::memory_order_acquire) == 0) {
    if (monotonic_ns() > give_up) {
      throw ProtocolError("core pid " + std::to_string(e.owner_pid) + " created " + where(name) +
                          " but has not started its loop within 2 s");
    }
    timespec pause{0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
  return segment;
}

}  // namespace archi
