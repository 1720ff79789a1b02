// archi-ctl record against real processes: the CSV is written as the telemetry comes, so a
// core killed or stopped mid-recording leaves a file with every tick up to the loss; the file
// grows while recording, not only at its end; the recorder's memory does not grow with the
// recording.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "process_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::connect_when_up;
using test::ctl;
using test::start_core;
using test::unique_shm_name;

/// The columns archi-ctl has always written.
constexpr const char* kHeader =
    "tick,time_s,x_d_m,y_d_m,theta_d_deg,x_m,y_m,theta_deg,err_x_mm,err_y_mm,err_theta_deg,"
    "q1_m,q2_m,q3_m,q4_m,f1_N,f2_N,f3_N,f4_N,fx_N,fy_N,mz_Nm,lambda_N,feed,state,fault,"
    "strategy,program_line,flags,wake_latency_us,compute_us";
constexpr std::size_t kColumns = 31;

/// A CSV file in /tmp, removed with the object.
class TempCsv {
 public:
  TempCsv() {
    static int n = 0;
    path_ =
        "/tmp/archi-test-" + std::to_string(getpid()) + "-record-" + std::to_string(++n) + ".csv";
    std::remove(path_.c_str());
  }
  ~TempCsv() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct Csv {
  bool exists = false;
  std::string header;
  std::vector<std::uint64_t> ticks;
  std::size_t malformed = 0;  ///< data lines without kColumns fields
  bool ends_with_newline = false;
};

Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream in(path, std::ios::binary);
  if (!in) return csv;
  csv.exists = true;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  csv.ends_with_newline = !text.empty() && text.back() == '\n';
  std::size_t at = 0;
  bool first = true;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    if (first) {
      csv.header = line;
      first = false;
      continue;
    }
    if (static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1 != kColumns) {
      ++csv.malformed;
      continue;
    }
    csv.ticks.push_back(std::stoull(line.substr(0, line.find(','))));
  }
  return csv;
}

std::size_t gaps(const std::vector<std::uint64_t>& ticks) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < ticks.size(); ++i)
    if (ticks[i] != ticks[i - 1] + 1) ++n;
  return n;
}

std::size_t file_size(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
}

/// From /proc/PID/status of a running process, in kB (0 when it is gone): VmHWM, the peak
/// resident set, and RssShmem, the shared memory it has touched (the core's segment: reading
/// the telemetry ring touches more of it until the whole 2.2 MB ring has been read).
struct Rss {
  long peak_kb = 0;
  long shared_kb = 0;
};
Rss rss(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  Rss r;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) r.peak_kb = std::stol(line.substr(6));
    if (line.rfind("RssShmem:", 0) == 0) r.shared_kb = std::stol(line.substr(9));
  }
  return r;
}

/// The core killed with `signal` while archi-ctl records: exit 3, and the file holds the
/// header and every tick from the first recorded to the last the core published.
void core_lost_mid_recording(int signal, const char* how) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  const TempCsv csv;
  test::Process recorder(test::binary("archi-ctl"),
                         {"--shm-name", shm, "record", "--seconds", "60", "--csv", csv.path()});
  // A second of recording in the file before the loss.
  const bool second_on_file =
      test::wait_until(10s, [&] { return read_csv(csv.path()).ticks.size() >= 2000; });
  const Csv before = read_csv(csv.path());
  ASSERT_TRUE(second_on_file) << "after 10 s the file has " << before.ticks.size()
                              << " samples: the recording is not written as it comes\n"
                              << recorder.output();
  core_process->kill(signal);
  ASSERT_TRUE(core_process->wait(5000ms)) << "the core did not end on signal " << signal;
  ::shm_unlink(("/" + shm).c_str());  // a SIGKILLed core leaves its segment (still mapped here)
  // What the core published last (the ring is still mapped here).
  std::vector<TelemetrySample> batch(kTelemetryRingSize);
  std::uint64_t last_published = 0;
  for (TelemetryRead r; (r = watcher.read_telemetry(batch)).count > 0;)
    last_published = batch[r.count - 1].tick;
  ASSERT_GT(last_published, 0u);

  const std::optional<int> rc = recorder.wait(5000ms);
  const std::string out = recorder.output();
  ASSERT_TRUE(rc) << "archi-ctl still recording 5 s after the core ended\n" << out;
  EXPECT_EQ(*rc, 3) << out;
  EXPECT_NE(out.find("core lost while recording"), std::string::npos) << out;
  const Csv file = read_csv(csv.path());
  ASSERT_TRUE(file.exists);
  EXPECT_EQ(file.header, kHeader);
  ASSERT_FALSE(file.ticks.empty()) << out;
  EXPECT_TRUE(file.ends_with_newline) << "a line cut short";
  EXPECT_EQ(file.malformed, 0u);
  EXPECT_EQ(gaps(file.ticks), 0u) << "ticks " << file.ticks.front() << ".." << file.ticks.back();
  EXPECT_EQ(file.ticks.back(), last_published) << "the file stops before the core's last tick";
  EXPECT_EQ(file.ticks.back() - file.ticks.front() + 1, file.ticks.size());
  EXPECT_NE(out.find("recorded " + std::to_string(file.ticks.size()) + " samples"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(" 0 dropped"), std::string::npos) << out;
  std::cout << "[measured] core " << how << " mid-recording: archi-ctl exit " << *rc
            << ", file kept " << file.ticks.size() << " samples (ticks " << file.ticks.front()
            << ".." << file.ticks.back() << ", the core's last " << last_published << "), "
            << gaps(file.ticks) << " gaps\n";
}

TEST(Recording, CoreKilledMidRecordingLeavesEveryTickUpToTheLoss) {
  core_lost_mid_recording(SIGKILL, "killed (SIGKILL)");
}

TEST(Recording, CoreStoppedBySigtermMidRecordingLeavesEveryTickUpToTheLoss) {
  core_lost_mid_recording(SIGTERM, "stopped (SIGTERM)");
}

TEST(Recording, FileGrowsWhileRecordingNotOnlyAtTheEnd) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  connect_when_up(shm);
  const TempCsv csv;
  const auto started = std::chrono::steady_clock::now();
  test::Process recorder(test::binary("archi-ctl"),
                         {"--shm-name", shm, "record", "--seconds", "4", "--csv", csv.path()});
  // Counted, not timed: how often the file grew while archi-ctl still ran, and how much of
  // the recording it already held just before archi-ctl ended. A recorder that buffered until
  // its end fails both, however loaded the machine is. The longest time without growth is
  // printed as a measurement only (this shared machine can starve any process for a second).
  std::size_t size = 0, growths = 0, size_before_exit = 0;
  auto last_growth = started;
  std::chrono::steady_clock::duration longest{};
  std::optional<int> rc;
  while (!(rc = recorder.wait(20ms))) {  // polls the size every 20 ms
    const std::size_t now_size = file_size(csv.path());
    const auto now = std::chrono::steady_clock::now();
    if (now_size != size) {
      longest = std::max(longest, now - last_growth);
      last_growth = now;
      size = now_size;
      ++growths;
    }
    size_before_exit = now_size;
  }
  const std::string out = recorder.output();
  ASSERT_EQ(*rc, 0) << out;
  const std::size_t final_size = file_size(csv.path());
  const double longest_ms = std::chrono::duration<double, std::milli>(longest).count();
  std::cout << "[measured] a 4 s recording grew " << growths
            << " times while archi-ctl ran; it held " << size_before_exit << " of " << final_size
            << " bytes at the last look before archi-ctl ended; longest time without growth "
            << longest_ms << " ms (from archi-ctl's start)\n";
  EXPECT_GE(growths, 8u) << "the file must grow as the telemetry comes\n" << out;
  EXPECT_GE(size_before_exit * 4, final_size * 3)
      << "three quarters of the recording must be in the file before archi-ctl ends\n"
      << out;
  const Csv file = read_csv(csv.path());
  EXPECT_EQ(file.header, kHeader);
  EXPECT_EQ(gaps(file.ticks), 0u);
  EXPECT_GT(file.ticks.size(), 7000u) << "about 8,000 ticks in 4 s at 2 kHz";
}

/// Peak RSS of archi-ctl recording `seconds` (polled every 20 ms until it exits).
Rss recording_rss(const std::string& shm, int seconds, std::size_t& samples) {
  const TempCsv csv;
  test::Process recorder(test::binary("archi-ctl"), {"--shm-name", shm, "record", "--seconds",
                                                     std::to_string(seconds), "--csv", csv.path()});
  Rss peak;
  std::optional<int> rc;
  while (!(rc = recorder.wait(20ms))) {
    const Rss now = rss(recorder.pid());
    peak.peak_kb = std::max(peak.peak_kb, now.peak_kb);
    peak.shared_kb = std::max(peak.shared_kb, now.shared_kb);
  }
  EXPECT_EQ(*rc, 0) << recorder.output();
  samples = read_csv(csv.path()).ticks.size();
  return peak;
}

TEST(Recording, MemoryDoesNotGrowWithTheLengthOfTheRecording) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP()
      << "a sanitizer's own allocator and shadow memory make resident memory say nothing here";
#endif
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  connect_when_up(shm);
  std::size_t short_samples = 0, long_samples = 0;
  const Rss short_run = recording_rss(shm, 2, short_samples);
  const Rss long_run = recording_rss(shm, 20, long_samples);
  const long short_private = short_run.peak_kb - short_run.shared_kb;
  const long long_private = long_run.peak_kb - long_run.shared_kb;
  std::cout << "[measured] archi-ctl record peak RSS (VmHWM): 2 s (" << short_samples
            << " samples) " << short_run.peak_kb << " kB, 20 s (" << long_samples << " samples) "
            << long_run.peak_kb << " kB; of which the core's shared segment " << short_run.shared_kb
            << " kB and " << long_run.shared_kb << " kB; own memory " << short_private << " kB and "
            << long_private << " kB\n";
  ASSERT_GT(short_run.peak_kb, 0);
  EXPECT_GT(long_samples, 8 * short_samples)
      << "the long recording must hold about ten times the samples";
  // Holding the 18 s more of samples would take 36,000 x sizeof(TelemetrySample) more.
  const long held_kb =
      static_cast<long>((long_samples - short_samples) * sizeof(TelemetrySample) / 1024);
  EXPECT_LT(long_private, short_private + 1024)
      << "memory grows with the length of the recording (holding every sample: +" << held_kb
      << " kB)";
  const long ring_kb = static_cast<long>(kTelemetryRingSize * sizeof(TelemetrySample) / 1024);
  EXPECT_LT(long_run.peak_kb, short_run.peak_kb + ring_kb + 1024)
      << "beyond the telemetry ring (" << ring_kb
      << " kB) being mapped in, memory grows with the recording";
}

}  // namespace
}  // namespace archi
