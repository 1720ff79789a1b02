// The state bar on a core that needs homing (archi-rtcore --plant comedi-sim): the SIMULATED
// BOARD badge, NOT HOMED, the Home button, what homing does, then HOMED; on the simulated plant
// the SIMULATED badge and no homing. On the simulated board the e-stop chain and the drives'
// inputs are lamps that follow the faults injected into it.
#include <QPushButton>
#include <QTextDocumentFragment>

#include "console_widgets.hpp"
#include "drive_lamps.hpp"
#include "sim_board_files.hpp"

#include "core_under_test.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"
#include "qt_test_app.hpp"
#include "state_bar.hpp"

namespace archi::console::testing {
namespace {

/// What a badge of the state bar reads, without its markup.
std::string plain(const QString& badge) {
  return QTextDocumentFragment::fromHtml(badge).toPlainText().trimmed().toStdString();
}

struct Window {
  explicit Window(const QString& plant) : core(plant), link(core.shm_name()) {
    link.start(20);
    window = std::make_unique<MainWindow>(config, link);
    window->show();
  }
  MachineConfig config = load_machine_config(ARCHI_SOURCE_DIR "/resources/archi.toml");
  CoreUnderTest core;
  MachineLink link;
  std::unique_ptr<MainWindow> window;
};

TEST(ConsoleHoming, ComediSimShowsNotHomedAndTheHomeButtonHomesItSayingWhatItDoes) {
  qt_app();
  Window w("comedi-sim");
  StateBar* bar = widget<StateBar>(*w.window, "stateBar");
  ASSERT_TRUE(wait_until([&] { return w.link.connected() && w.link.latest().has_value(); }, 8000));
  ASSERT_TRUE(wait_until([&] { return bar->homing_text().contains("NOT HOMED"); }, 2000))
      << bar->homing_text().toStdString();
  EXPECT_TRUE(bar->connection_text().contains("simulated Comedi board"));
  EXPECT_EQ(plain(bar->plant_text()), "SIMULATED BOARD");
  EXPECT_TRUE(widget<QWidget>(*w.window, "plantBadge")->isVisibleTo(w.window.get()));
  auto* doing = widget<QWidget>(*w.window, "homingText");
  EXPECT_TRUE(doing->isVisibleTo(w.window.get()));
  EXPECT_TRUE(bar->homing_activity().contains("not homed")) << bar->homing_activity().toStdString();
  EXPECT_FALSE(bar->home_button()->isEnabled()) << "Home needs the drives on";
  ASSERT_TRUE(wait_until([&] { return bar->enable_button()->isEnabled(); }, 2000));
  bar->enable_button()->click();
  ASSERT_TRUE(wait_until([&] { return bar->home_button()->isEnabled(); }, 3000));
  bar->home_button()->click();
  ASSERT_TRUE(wait_until([&] { return w.link.status().homing != 0; }, 3000))
      << "homing never started";
  // While it searches, the bar says how: the drives toward -x to their references.
  EXPECT_TRUE(wait_until([&] { return bar->homing_activity().contains("toward -x"); }, 2000))
      << bar->homing_activity().toStdString();
  // The search at 20 mm/s and the move to the safe pose: seconds; waited for generously.
  ASSERT_TRUE(
      wait_until([&] { return w.link.status().homed && w.link.status().homing == 0; }, 60000))
      << w.link.status().homing_message();
  EXPECT_TRUE(wait_until([&] { return plain(bar->homing_text()) == "HOMED"; }, 2000))
      << bar->homing_text().toStdString();
  EXPECT_TRUE(
      wait_until([&] { return bar->homing_activity() == "Homing: homed, at the safe pose"; }, 2000))
      << bar->homing_activity().toStdString();
}

TEST(ConsoleHoming, TheLampsFollowTheBoardsInputs) {
  qt_app();
  test::SimBoard board;  // before the core: it reads the files' names from its environment
  Window w("comedi-sim");
  auto* lamps = widget<DriveLamps>(*w.window, "driveLamps");
  ASSERT_TRUE(wait_until([&] { return w.link.connected() && w.link.latest().has_value(); }, 8000));
  const QString quiet =
      "e-stop chain closed; drive 1: amplifier ok, limit off, home off, encoder not wired";
  ASSERT_TRUE(wait_until([&] { return lamps->describe().startsWith(quiet); }, 3000))
      << lamps->describe().toStdString();
  EXPECT_TRUE(lamps->isVisibleTo(w.window.get()));
  EXPECT_LE(w.window->minimumSizeHint().width(), 1600) << "every lamp shown, on a 1600 px screen";
  board.inject("amplifier_fault=2 limit_switch=3");
  ASSERT_TRUE(wait_until(
      [&] {
        return lamps->describe().contains("drive 2: amplifier fault") &&
               lamps->describe().contains("drive 3: amplifier ok, limit switch active");
      },
      3000))
      << lamps->describe().toStdString();
  EXPECT_TRUE(lamps->describe().contains("drive 1: amplifier ok, limit off"));
  board.inject("estop_open=1");
  ASSERT_TRUE(wait_until([&] { return lamps->describe().startsWith("e-stop chain open"); }, 3000))
      << lamps->describe().toStdString();
  board.inject("");
  ASSERT_TRUE(wait_until([&] { return lamps->describe().startsWith(quiet); }, 3000))
      << lamps->describe().toStdString();
  EXPECT_TRUE(lamps->describe().contains("drive 2: amplifier ok"));
}

TEST(ConsoleHoming, SimulatedPlantShowsItsBadgeAndNoHoming) {
  qt_app();
  Window w("sim");
  StateBar* bar = widget<StateBar>(*w.window, "stateBar");
  ASSERT_TRUE(wait_until([&] { return w.link.connected() && w.link.latest().has_value(); }, 8000));
  wait_until([] { return false; }, 200);
  EXPECT_FALSE(bar->home_button()->isVisibleTo(w.window.get()));
  EXPECT_FALSE(widget<QWidget>(*w.window, "homingText")->isVisibleTo(w.window.get()));
  EXPECT_EQ(plain(bar->plant_text()), "SIMULATED");
  auto* lamps = widget<DriveLamps>(*w.window, "driveLamps");
  EXPECT_FALSE(lamps->isVisibleTo(w.window.get())) << "no input is wired on the simulated plant";
}

}  // namespace
}  // namespace archi::console::testing
