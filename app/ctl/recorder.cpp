#include "recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "archi/protocol/layout.hpp"
#include "archi/protocol/telemetry_csv.hpp"

namespace archi {

namespace {

std::string why(int error) { return std::generic_category().message(error); }

}  // namespace

CsvRecorder::CsvRecorder(std::string path) : path_(std::move(path)), batch_(kTelemetryRingSize) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw RecordError("cannot create '" + path_ + "': " + why(errno) +
                      "; give --csv a writable file");
  text_ = telemetry_csv_header() + '\n';
  write_text();
  sync();
}

CsvRecorder::~CsvRecorder() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t CsvRecorder::drain(CoreClient& core) {
  const TelemetryRead r = core.read_telemetry(batch_);
  if (r.count > 0) {
    const std::span<const TelemetrySample> got(batch_.data(), r.count);
    if (samples_ == 0) first_tick_ = got.front().tick;
    for (std::size_t i = 0; i < got.size(); i += kLinesPerWrite) {
      const auto lines = got.subspan(i, std::min(kLinesPerWrite, got.size() - i));
      for (const TelemetrySample& s : lines) append_telemetry_csv_row(text_, s);
      write_text();
      samples_ += lines.size();
      last_tick_ = lines.back().tick;
    }
  }
  if (monotonic_ns() - last_sync_ns_ >= kSyncEveryNs) sync();
  return r.count;
}

void CsvRecorder::drain_all(CoreClient& core) {
  while (drain(core) > 0) {
  }
  sync();
}

void CsvRecorder::write_text() {
  const std::string_view text = text_;
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw RecordError("cannot write '" + path_ + "' after " + std::to_string(samples_) +
                        " samples: " + why(errno) +
                        " (they are in the file; free space or choose another --csv)");
    done += static_cast<std::size_t>(n);
  }
  text_.clear();
}

void CsvRecorder::sync() {
  if (::fdatasync(fd_) != 0 && errno != EINVAL)  // EINVAL: a pipe or a device, nothing to sync
    throw RecordError("cannot write '" + path_ + "' to its disk: " + why(errno));
  last_sync_ns_ = monotonic_ns();
}

std::string CsvRecorder::summary(const CoreClient& core) const {
  std::string s = std::to_string(samples_) + " samples";
  if (samples_ > 0) {
    s += " (ticks " + std::to_string(first_tick_) + ".." + std::to_string(last_tick_) + ", " +
         std::to_string(last_tick_ - first_tick_ + 1) + " produced over the recording)";
  }
  return s + " in " + path_ + ", " + std::to_string(core.telemetry_dropped_total()) + " dropped";
}

}  // namespace archi
