// What the console shows of machine states a test core cannot be brought to on demand: a
// core on hardware (the plant badge reads HARDWARE when the status says so, whatever the
// plant's name, and so does a kind the console does not know), and a streamed program that
// ran dry (the queue readout says it holds and counts the holds). The state bar and the
// Program tab are given the status such a core publishes.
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

std::string plant_badge_for(PlantKind kind, const char* plant_name) {
  StateBar bar;
  StatusSnapshot s;
  s.plant_kind = kind;
  copy_text(s.plant, plant_name);
  bar.show_connected("archi", s, 0);
  return QTextDocumentFragment::fromHtml(bar.plant_text()).toPlainText().trimmed().toStdString();
}

TEST(PlantBadge, SaysWhatTheCoreSaysItDrivesWhateverThePlantsName) {
  qt_app();
  EXPECT_EQ(plant_badge_for(PlantKind::simulated, "simulated plant"), "SIMULATED");
  EXPECT_EQ(plant_badge_for(PlantKind::simulated_board, "simulated Comedi board"),
            "SIMULATED BOARD");
  EXPECT_EQ(plant_badge_for(PlantKind::hardware, "Comedi /dev/comedi0"), "HARDWARE");
  for (const char* name : {"simulated plant", "simulated Comedi board", "EtherCAT drives", ""})
    EXPECT_EQ(plant_badge_for(PlantKind::hardware, name), "HARDWARE") << "named '" << name << "'";
  EXPECT_EQ(plant_badge_for(PlantKind::simulated, "Comedi /dev/comedi0"), "SIMULATED");
  EXPECT_EQ(plant_badge_for(StatusSnapshot{}.plant_kind, "simulated plant"), "HARDWARE")
      << "a status that does not say is taken for hardware";
  EXPECT_EQ(plant_badge_for(static_cast<PlantKind>(7), "simulated plant"), "HARDWARE")
      << "a kind this build does not know is taken for hardware";
}

TEST(PlantBadge, IsClearedWhileNoCoreAnswers) {
  qt_app();
  StateBar bar;
  StatusSnapshot s;
  s.plant_kind = PlantKind::hardware;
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
