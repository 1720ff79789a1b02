// A program of 10⁵ segments from the console's Program tab through a real core: more than the
// core's queue of kProgramCapacity, so the console's command thread streams it while it runs.
// It runs to its end without a hold; the queue readout shows the stream while it runs.
// The console's peak resident memory over the load, the check and the run of such a program
// does not grow with its length beyond its text and its parsed lines.
// Widgets are reached by their object names.
#include <QPushButton>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "archi/trajectory/sample.hpp"
#include "backplot_path.hpp"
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

/// Starts the peak resident memory again from what is resident now (Linux: clear_refs 5).
void reset_peak() { std::ofstream("/proc/self/clear_refs") << "5"; }

TEST_F(Streaming, AHundredThousandSegmentProgramRunsToItsEndFromTheProgramTab) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  // Sixteen turns of a circle of 0.05 mm chords at 12 m/min, blended within 0.02 mm.
  const auto turn = test::contour(50.0, 0.05, false);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 16; ++k) points.insert(points.end(), turn.begin(), turn.end() - 1);
  points.push_back(turn.back());
  const std::string text = test::program_of(points, 12000.0, "G64 P0.02");
  ASSERT_TRUE(panel->load_text(QString::fromStdString(text), "circles.ngc"));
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
  EXPECT_LT((end - points.back()).norm(), 1e-9) << "at the program's end";
  EXPECT_EQ(s.program, ProgramState::empty) << "a streamed program is not kept to run again";
}

/// Loads, checks and runs `text` from the Program tab to its end: the peak resident memory
/// above what was resident before (kB), and the segments the core received.
struct RunMemory {
  long peak_kB = 0, above_kB = 0;
  std::int32_t segments = 0;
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
    const long before = resident_kB("VmRSS");
    reset_peak();
    EXPECT_TRUE(panel->load_text(program, "circles.ngc"));
    program = {};
    EXPECT_TRUE(wait_until([&] { return panel->start_button()->isEnabled(); }, timeout_ms))
        << panel->error_text().toStdString();
    EXPECT_LE(view->program_segments(), kBackplotPieces) << "the backplot is bounded";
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
  const RunMemory shorter = run(2, short_text, short_lines);
  const RunMemory longer = run(long_turns, long_text, long_lines);
  std::cout << "[memory] " << shorter.segments << " segments: peak " << shorter.peak_kB << " kB, "
            << shorter.above_kB << " kB above the start; " << longer.segments << " segments: peak "
            << longer.peak_kB << " kB, " << longer.above_kB << " kB above the start; text "
            << short_text / 1024 << " and " << long_text / 1024 << " kB, parsed lines "
            << sizeof(Block) << " B each\n";
  ASSERT_GE(longer.segments, 100'000);
  ASSERT_LE(shorter.segments, 15'000);
  // What may grow with the length: the text (with the panel's copy and its line index) and
  // the parsed blocks, one per line; 8 MB for the allocator's slack.
  const double allowed_kB =
      (3.0 * static_cast<double>(long_text - short_text) +
       static_cast<double>((sizeof(Block) + 16) * (long_lines - short_lines))) /
          1024.0 +
      8192.0;
  EXPECT_LT(static_cast<double>(longer.above_kB - shorter.above_kB), allowed_kB)
      << "the console holds something per segment";
}

}  // namespace
}  // namespace archi::console::testing
