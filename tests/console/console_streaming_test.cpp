// A program of 10⁵ segments from the console's Program tab through a real core: more than the
// core's queue of kProgramCapacity, so the console's command thread streams it while it runs.
// It runs to its end without a hold; the queue readout shows the stream while it runs. A
// stream that comes too late holds the machine along the path, which the readout says and
// counts, and goes on when the rest arrives.
// The console's peak resident memory over the load, the check and the run of such a program
// does not grow with its length beyond its text and its line index: it keeps no parsed line
// (a Block, 264 B) per line of the program, and nothing per segment.
// Widgets are reached by their object names.
#include <malloc.h>

#include <QPushButton>
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <span>
#include <string>

#include "archi/program/parse_program.hpp"
#include "archi/protocol/command.hpp"
#include "archi/trajectory/sample.hpp"
#include "backplot_path.hpp"
#include "checked_program.hpp"
#include "console_widgets.hpp"
#include "contour_program.hpp"
#include "core_under_test.hpp"
#include "live_text.hpp"
#include "mechanism_view.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

class Streaming : public ConsoleOnCore {};

/// `turns` times round a circle of 0.05 mm chords at 12 m/min, blended within 0.02 mm: about
/// 6,300 segments a turn.
std::string circles(int turns) {
  const auto turn = test::contour(50.0, 0.05, false);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < turns; ++k) points.insert(points.end(), turn.begin(), turn.end() - 1);
  points.push_back(turn.back());
  return test::program_of(points, 12000.0, "G64 P0.02");
}

/// kB of this process's resident memory: now (VmRSS) or at its peak (VmHWM).
long resident_kB(const std::string& which) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind(which + ":", 0) == 0) return std::stol(line.substr(which.size() + 1));
  return -1;
}

/// Starts the peak resident memory again from what is resident now (Linux: clear_refs 5),
/// the heap's free memory first given back (glibc: malloc_trim), so that what an earlier run
/// left free is not counted as resident before a run that reuses it.
void reset_peak() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

TEST_F(Streaming, AHundredThousandSegmentProgramRunsToItsEndFromTheProgramTab) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(panel->load_text(QString::fromStdString(circles(16)), "circles.ngc"));
  ASSERT_TRUE(wait_until([&] { return panel->start_button()->isEnabled(); }, 60000))
      << panel->error_text().toStdString();
  panel->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 10000));
  auto* queue = widget<LiveText>(*panel, "programQueue");
  EXPECT_TRUE(wait_until([&] { return queue->text().contains("streaming · held 0×"); }, 5000))
      << queue->text().toStdString();
  const std::int32_t received_early = status().program_segments;
  std::int32_t received = 0;  // the core unloads a streamed program at its end: seen while it runs
  ASSERT_TRUE(wait_until(
      [&] {
        received = std::max(received, status().program_segments);
        return status().program != ProgramState::running;
      },
      60000))
      << queue->text().toStdString();
  EXPECT_TRUE(wait_at_rest());
  const StatusSnapshot& s = status();
  EXPECT_EQ(s.fault, FaultCode::none) << s.fault_message();
  EXPECT_EQ(s.program_starved, 0u) << "the console kept the queue full";
  EXPECT_GE(received, 100'000) << "all of it reached the core";
  EXPECT_LE(received_early, static_cast<std::int32_t>(kProgramCapacity) + 1024);
  const Eigen::Vector2d end(s.setpoint[0], s.setpoint[1]);
  EXPECT_LT((end - test::contour(50.0, 0.05, false).back()).norm(), 1e-9) << "at its end";
  EXPECT_EQ(s.program, ProgramState::empty) << "a streamed program is not kept to run again";
}

/// A program's segments that come too late: the first `early` at once, the rest only once
/// `release` is set (as a planner that falls behind).
class LateSegments final : public SegmentSource {
 public:
  LateSegments(std::vector<Segment> segments, std::size_t early, const std::atomic<bool>& release)
      : segments_(std::move(segments)), early_(early), release_(release) {}
  std::size_t size() const override { return segments_.size(); }
  std::size_t ready(std::size_t first) const override {
    const std::size_t end = release_.load() ? segments_.size() : early_;
    return end > first ? end - first : 0;
  }
  std::span<const Segment> take(std::size_t first, std::size_t n) override {
    return std::span<const Segment>(segments_).subspan(first, std::min(n, ready(first)));
  }

 private:
  std::vector<Segment> segments_;
  std::size_t early_;
  const std::atomic<bool>& release_;
};

TEST_F(Streaming, AStreamThatComesLateHoldsAndTheQueueLineSaysSoAndCountsTheHold) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  auto* queue = widget<LiveText>(*panel, "programQueue");
  const ParsedProgram program = parse_program(circles(3));
  ASSERT_TRUE(program) << to_string(program.error());
  const ProgramCheck check = plan_and_check(program.value(), setpoint(), config_);
  ASSERT_TRUE(check.ok) << check.verdict.reason;
  const std::size_t early = kProgramCapacity + 4000;
  ASSERT_GT(check.segments.size(), early + 4000);
  const Segment last = check.segments.back();
  std::atomic<bool> release{false};
  std::optional<CommandReply> loaded;
  link_->send_program(
      [&] { return std::make_unique<LateSegments>(check.segments, early, release); }, nullptr,
      [&](const CommandReply& r) { loaded = r; });
  ASSERT_TRUE(wait_until([&] { return loaded.has_value(); }, 10000));
  ASSERT_TRUE(loaded->accepted) << loaded->text;
  std::optional<CommandReply> started;
  link_->send(Command::make(CommandKind::program_start), nullptr,
              [&](const CommandReply& r) { started = r; });
  ASSERT_TRUE(wait_until([&] { return started.has_value(); }, 5000));
  ASSERT_TRUE(started->accepted) << started->text;

  // The core runs out of segments, slows to a hold along the path and says so.
  ASSERT_TRUE(wait_until([&] { return status().program_starved == 1; }, 20000))
      << queue->text().toStdString();
  EXPECT_TRUE(wait_until([&] { return queue->text().startsWith("HOLDING"); }, 2000))
      << queue->text().toStdString();
  EXPECT_TRUE(queue->text().contains("held 1×")) << queue->text().toStdString();
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  EXPECT_EQ(status().program, ProgramState::running) << "a hold, not an end";
  // The rest comes: the program goes on to its end, the hold counted once.
  release = true;
  EXPECT_TRUE(wait_until([&] { return queue->text().contains("streaming · held 1×"); }, 5000))
      << queue->text().toStdString();
  ASSERT_TRUE(wait_until([&] { return status().program != ProgramState::running; }, 30000));
  EXPECT_TRUE(wait_at_rest());
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  EXPECT_EQ(status().program_starved, 1u);
  EXPECT_LT((setpoint().head<2>() - last.end.head<2>()).norm(), 1e-9) << "at the program's end";
}

/// Loads, checks and runs `text` from the Program tab to its end: the peak resident memory
/// above what was resident before (kB), and the segments the core received.
struct RunMemory {
  long peak_kB = 0, above_kB = 0;
  std::int32_t segments = 0;
  std::size_t pieces = 0;  ///< the backplot's
};

TEST_F(Streaming, TheConsolesPeakMemoryDoesNotGrowWithTheProgramsLength) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  auto* view = widget<MechanismView>(*window_, "mechanismView");
  // ARCHI_CONSOLE_MEMORY_TURNS: the longer program's turns (16 by default, 160 for 10⁶
  // segments: about 7 minutes).
  const char* asked = std::getenv("ARCHI_CONSOLE_MEMORY_TURNS");
  const int long_turns = asked != nullptr ? std::max(16, std::atoi(asked)) : 16;
  const int timeout_ms = 120000 * (long_turns / 16);
  const auto run = [&](int turns, std::size_t& text_bytes, std::size_t& lines) {
    RunMemory m;
    std::string text = circles(turns);
    text_bytes = text.size();
    lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    QString program = QString::fromStdString(text);
    text = {};
    reset_peak();
    const long before = resident_kB("VmRSS");
    EXPECT_TRUE(panel->load_text(program, "circles.ngc"));
    program = {};
    EXPECT_TRUE(wait_until([&] { return panel->start_button()->isEnabled(); }, timeout_ms))
        << panel->error_text().toStdString();
    m.pieces = view->program_segments();
    EXPECT_LE(m.pieces, kBackplotPieces) << "the backplot is bounded";
    panel->start_button()->click();
    EXPECT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 20000));
    EXPECT_TRUE(wait_until(
        [&] {
          m.segments = std::max(m.segments, status().program_segments);
          return status().program != ProgramState::running;
        },
        timeout_ms));
    EXPECT_TRUE(wait_at_rest());
    EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
    m.peak_kB = resident_kB("VmHWM");
    m.above_kB = m.peak_kB - before;
    return m;
  };
  std::size_t short_text = 0, long_text = 0, short_lines = 0, long_lines = 0;
  run(2, short_text, short_lines);  // first: what the process allocates once (threads, caches)
  const RunMemory shorter = run(2, short_text, short_lines);
  const RunMemory longer = run(long_turns, long_text, long_lines);
  std::cout << "[memory] " << shorter.segments << " segments: peak " << shorter.peak_kB << " kB, "
            << shorter.above_kB << " kB above the start; " << longer.segments << " segments: peak "
            << longer.peak_kB << " kB, " << longer.above_kB << " kB above the start; backplot "
            << shorter.pieces << " and " << longer.pieces << " pieces; text " << short_text / 1024
            << " and " << long_text / 1024 << " kB, parsed lines " << sizeof(Block) << " B each\n";
  ASSERT_GE(longer.segments, 100'000);
  ASSERT_LE(shorter.segments, 15'000);
  // What may grow with the length: the text (with the panel's copy) and its line index, one
  // offset a line; the backplot up to kBackplotPieces, which a long program's reaches before its
  // pieces are joined (in the check's BackplotPath, the check's result and the view, one
  // Segment a piece); 8 MB for the allocator's slack: 26 MB at 16 turns, where the console grew
  // 2.6, 3.2, 3.9, 13.8 and 18.4 MB in five runs on Dec 25. Not the parsed
  // blocks, sizeof(Block) a line: held whole (as before #13), the console grew 34 MB.
  const double allowed_kB =
      (3.0 * static_cast<double>(long_text - short_text) +
       static_cast<double>(sizeof(qsizetype) * (long_lines - short_lines)) +
       3.0 * static_cast<double>(sizeof(Segment) * (kBackplotPieces - shorter.pieces))) /
          1024.0 +
      8192.0;
  EXPECT_LT(static_cast<double>(longer.above_kB - shorter.above_kB), allowed_kB)
      << "the console holds something per line or per segment: the parsed program whole?";
}

}  // namespace
}  // namespace archi::console::testing
