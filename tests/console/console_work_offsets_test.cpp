// The work offsets in the window, against a real core: the active system and its zero under
// the mechanism view, "Touch off" asking first and then making the current pose the zero,
// and a loaded program checked again in the new work coordinates.
#include <QAbstractButton>
#include <QMessageBox>
#include <QPushButton>
#include <QTimer>

#include "archi/protocol/command.hpp"
#include "console_widgets.hpp"
#include "core_under_test.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"
#include "work_offset_bar.hpp"

namespace archi::console::testing {
namespace {

using WorkOffsetConsole = ConsoleOnCore;

/// Clicks `button` in the next modal message box; what it asked goes to `asked`.
void answer_dialog(const QString& button, QString* asked) {
  QTimer::singleShot(0, [button, asked] {
    auto* t = new QTimer();
    QObject::connect(t, &QTimer::timeout, [t, button, asked] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (!box) return;
      *asked = box->text();
      for (QAbstractButton* b : box->buttons())
        if (b->text() == button) b->click();
      t->deleteLater();
    });
    t->start(10);
  });
}

TEST_F(WorkOffsetConsole, TouchOffAsksFirstThenMakesTheCurrentPoseTheZero) {
  WorkOffsetBar* bar = widget<WorkOffsetBar>(*window_, "workOffsetBar");
  ASSERT_TRUE(wait_until([&] { return bar->touch_off_button()->isEnabled(); }, 3000));
  EXPECT_TRUE(bar->text().startsWith("G54 active")) << bar->text().toStdString();

  QString asked;
  answer_dialog("Cancel", &asked);
  bar->touch_off_button()->click();
  EXPECT_EQ(asked, "Make the current pose the zero of G54?");
  pump(200);
  EXPECT_EQ(status().work_offsets, WorkOffsets{}) << "cancelled: nothing sent";

  answer_dialog("Touch off G54", &asked);
  bar->touch_off_button()->click();
  ASSERT_TRUE(wait_until(
      [&] { return (from_wire(status().work_offsets.system[0]) - measured()).norm() < 1e-5; },
      3000))
      << "G54's zero is where the nacelle is";
  ASSERT_TRUE(wait_until([&] { return bar->text().contains("X 0.000 Y 0.000 C 0.000"); }, 2000))
      << bar->text().toStdString();
}

TEST_F(WorkOffsetConsole, ALoadedProgramIsCheckedAgainInTheNewWorkCoordinates) {
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  // From the start pose, in work coordinates at zero: 50 mm along x.
  const Pose start = measured();
  const QString text = QString("G90 G0 X%1 Y%2 C%3\nG1 X%4 F3000\nM2\n")
                           .arg(start.x() * 1000.0, 0, 'f', 3)
                           .arg(start.y() * 1000.0, 0, 'f', 3)
                           .arg(degrees(start.z()), 0, 'f', 3)
                           .arg(start.x() * 1000.0 + 50.0, 0, 'f', 3);
  ASSERT_TRUE(program->load_text(text, "offset.ngc"));
  ASSERT_TRUE(wait_until([&] { return program->checked_plan(setpoint()) != nullptr; }, 5000))
      << program->error_text().toStdString();
  const double end_before = program->checked_plan(setpoint())->end.x();

  // G54 20 mm further along x: the same program ends 20 mm further.
  link_->send(Command::set_work_offset(1, Pose(0.02, 0.0, 0.0)));
  ASSERT_TRUE(wait_until([&] { return status().work_offsets.system[0][0] == 0.02; }, 3000));
  ASSERT_TRUE(wait_until(
      [&] {
        const auto plan = program->checked_plan(setpoint());
        return plan && std::abs(plan->end.x() - end_before - 0.02) < 1e-9;
      },
      5000))
      << program->error_text().toStdString();
}

}  // namespace
}  // namespace archi::console::testing
