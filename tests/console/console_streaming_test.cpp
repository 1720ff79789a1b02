// A program of 10⁵ segments from the console's Program tab through a real core: more than the
// core's queue of kProgramCapacity, so the console's command thread streams it while it runs.
// It runs to its end without a hold; the queue readout shows the stream while it runs.
// Widgets are reached by their object names.
#include <QPushButton>
#include <algorithm>
#include <string>

#include "archi/trajectory/sample.hpp"
#include "console_widgets.hpp"
#include "contour_program.hpp"
#include "core_under_test.hpp"
#include "live_text.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

class Streaming : public ConsoleOnCore {};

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

}  // namespace
}  // namespace archi::console::testing
