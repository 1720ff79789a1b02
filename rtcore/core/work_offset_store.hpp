#pragma once
// Where the core keeps its work offsets across restarts: a TOML state file (by default
// /var/lib/archi/work-offsets.toml, archi-rtcore --state-dir). The tick publishes each new
// table into a seqlock; the service thread writes the latest one to the file (a temporary
// file, fsync, then rename over the old one: a crash leaves the old table or the new, never
// half of one). The tick never waits for the disk.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

#include "archi/protocol/seqlock.hpp"
#include "archi/protocol/work_offsets.hpp"

namespace archi {

/// The state file's name inside the state directory.
inline constexpr const char* kWorkOffsetFileName = "work-offsets.toml";

/// What a state file held.
struct WorkOffsetFile {
  WorkOffsets table{};  ///< all zero, G54 active, when the file is missing or unusable
  bool found = false;   ///< the file exists
  /// Empty if the table is the file's (or the file is missing); otherwise what is wrong with
  /// it, naming it, and what to do.
  std::string problem;
};

/// Reads `file`. Missing: zeros, no problem. Unreadable, malformed or not a work-offset file:
/// zeros and the problem, and the file is renamed to `file`.bad so that the next change does
/// not overwrite what the operator may want to recover. Not real-time.
WorkOffsetFile read_work_offsets(const std::filesystem::path& file);

/// Writes `table` to `file` atomically (temporary file beside it, fsync, rename, fsync of the
/// directory), making the directory first if it is missing. Throws std::runtime_error naming the
/// file and the cause. Not real-time.
void write_work_offsets(const std::filesystem::path& file, const WorkOffsets& table);

class WorkOffsetStore {
 public:
  explicit WorkOffsetStore(std::filesystem::path file) : file_(std::move(file)) {}

  const std::filesystem::path& file() const { return file_; }

  /// Hands a changed table to the service thread. Real-time.
  void publish(const WorkOffsets& table) noexcept { latest_.store(table); }

  /// Writes the latest table published since the last call, if any; a failure is written to
  /// `log` and counted, and the table is written again at the next change. Not real-time.
  void save_pending(std::FILE* log, const char* prefix);

  /// Writes that failed since start. Real-time.
  std::uint32_t failures() const noexcept { return failures_.load(std::memory_order_acquire); }

 private:
  std::filesystem::path file_;
  Seqlock<WorkOffsets> latest_;
  std::uint64_t saved_version_ = 0;  ///< service thread only
  std::atomic<std::uint32_t> failures_{0};
};

}  // namespace archi
