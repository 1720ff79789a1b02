// What the console shows of machine states a test core cannot be brought to on demand: a
// core on hardware (the plant badge reads HARDWARE, and so does a plant whose name the
// console does not know), and a streamed program that ran dry (the queue readout says it
// holds and counts the holds). The state bar and the Program tab are given the status such a
// core publishes.
#include <QTextDocumentFragment>
#include <string>

#include <gtest/gtest.h>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/status.hpp"
#include "console_widgets.hpp"
#include "live_text.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"
#include "state_bar.hpp"

namespace archi::console::testing {
namespace {

std::string plant_badge_for(const char* plant_name) {
  StateBar bar;
  StatusSnapshot s;
  copy_text(s.plant, plant_name);
  bar.show_connected("archi", s, 0);
  return QTextDocumentFragment::fromHtml(bar.plant_text()).toPlainText().trimmed().toStdString();
}

TEST(PlantBadge, NamesEachPlantAndTakesAnUnknownOneForHardware) {
  qt_app();
  EXPECT_EQ(plant_badge_for("simulated plant"), "SIMULATED");
  EXPECT_EQ(plant_badge_for("simulated Comedi board"), "SIMULATED BOARD");
  EXPECT_EQ(plant_badge_for("Comedi /dev/comedi0"), "HARDWARE");
  EXPECT_EQ(plant_badge_for("EtherCAT drives"), "HARDWARE") << "unknown: taken for hardware";
  EXPECT_EQ(plant_badge_for(""), "HARDWARE");
}

TEST(PlantBadge, IsClearedWhileNoCoreAnswers) {
  qt_app();
  StateBar bar;
  StatusSnapshot s;
  copy_text(s.plant, "Comedi /dev/comedi0");
  bar.show_connected("archi", s, 0);
  ASSERT_FALSE(bar.plant_text().isEmpty());
  bar.show_disconnected("core lost");
  EXPECT_TRUE(bar.plant_text().isEmpty()) << "no claim about a plant no core reports";
  bar.show_connected("archi", s, 0);
  EXPECT_TRUE(bar.plant_text().contains("HARDWARE")) << "shown again by the next core";
}

TEST(ProgramQueue, AStarvedStreamSaysItHoldsAndCountsTheHolds) {
  qt_app();
  ProgramPanel panel{MachineConfig{}};
  auto* queue = widget<LiveText>(panel, "programQueue");
  StatusSnapshot s;
  s.program = ProgramState::running;
  s.program_capacity = 8192;
  s.program_more = true;
  s.program_segment = 5000;
  s.program_checked = 8000;
  s.program_starved = 2;
  panel.show_queue(s);
  EXPECT_EQ(queue->text().toStdString(), "core queue 3000 of 8192 segments · streaming · held 2×");
  s.program_checked = 5001;  // only the running segment left: it holds for the next part
  s.program_starved = 3;
  panel.show_queue(s);
  EXPECT_EQ(queue->text().toStdString(), "HOLDING: waiting for the program's next part · held 3×");
}

}  // namespace
}  // namespace archi::console::testing
