#pragma once
// archi-ctl record: telemetry streamed to a CSV file as it arrives, in constant memory.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "archi/protocol/client.hpp"

namespace archi {

/// The recording file could not be created or written (the message names the file and why).
struct RecordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Appends every telemetry sample a client reads to a CSV file (the columns of
/// protocol/telemetry_csv.hpp, the console's too). Memory is fixed: one batch of the ring's size
/// and the text of kLinesPerWrite lines. Each drain() writes what it read straight to the file (the
/// kernel then has it: a crash of this process or of the core loses nothing already drained); the
/// file is also synced to the disk at least every kSyncEveryNs.
class CsvRecorder {
 public:
  static constexpr std::int64_t kSyncEveryNs = 1'000'000'000;
  static constexpr std::size_t kLinesPerWrite = 256;

  /// Creates (or truncates) `path` and writes the header line. Throws RecordError.
  explicit CsvRecorder(std::string path);
  ~CsvRecorder();
  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  /// Reads what the core published since the previous call and appends it to the file.
  /// Returns how many samples were appended. Throws RecordError on a write error.
  std::size_t drain(CoreClient& core);
  /// Drains until nothing is left, then syncs: for a core that is gone (what it published
  /// is still mapped here). A live core would keep it draining.
  void drain_all(CoreClient& core);
  /// Syncs the file to the disk. Throws RecordError.
  void sync();

  const std::string& path() const { return path_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t first_tick() const { return first_tick_; }
  std::uint64_t last_tick() const { return last_tick_; }
  /// One line: how many samples, which ticks, how many were produced and dropped.
  std::string summary(const CoreClient& core) const;

 private:
  void write_text();

  std::string path_;
  int fd_ = -1;
  std::vector<TelemetrySample> batch_;
  std::string text_;  ///< the rows not yet written; its capacity is kept
  std::uint64_t samples_ = 0;
  std::uint64_t first_tick_ = 0;
  std::uint64_t last_tick_ = 0;
  std::int64_t last_sync_ns_ = 0;
};

}  // namespace archi
