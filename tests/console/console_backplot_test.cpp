// The backplot and the program view against a real core: the program's segments on the
// mechanism view, a line picked on one highlighted on the other, zoom and pan, and a program
// of 10⁶ lines loaded in the background (the event loop keeps running; it can be cancelled),
// a program run from a line picked in the view.
// Widgets are reached by their object names.
#include <QElapsedTimer>
#include <QFile>
#include <QProgressBar>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolButton>
#include <QWheelEvent>
#include <algorithm>
#include <cstdio>
#include <string>

#include "console_widgets.hpp"
#include "core_under_test.hpp"
#include "mechanism_view.hpp"
#include "program_panel.hpp"
#include "program_view.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

class Backplot : public ConsoleOnCore {
 protected:
  MechanismView* mechanism() { return widget<MechanismView>(*window_, "mechanismView"); }
  ProgramView* program_view() { return widget<ProgramView>(*window_, "programView"); }
};

// From the simulated plant's start (950 mm, −500 mm, 90°): a rapid, a feed, a clockwise
// half circle about (1150, −500) of radius 50 mm, a rapid back; exact stops, one segment each.
constexpr const char* kProgram =
    "G21 G90 G61\n"  // exact stop: one segment per move
    "G0 X1000 Y-500\n"
    "G1 X1100 Y-500 F3000\n"
    "G2 X1200 Y-500 I50 J0\n"
    "G0 X1000 Y-550\n"
    "M2\n";

/// A program of `lines` lines: small feed moves to and fro, then M2.
QString write_long_program(const QTemporaryDir& dir, int lines) {
  const QString path = dir.filePath("long.ngc");
  std::string text = "G21 G90 F3000\n";
  text.reserve(static_cast<std::size_t>(lines) * 24);
  char line[64];
  for (int i = 1; i < lines - 1; ++i) {
    std::snprintf(line, sizeof line, "G1 X%d Y-500\n", 950 + (i % 2) * 2);
    text += line;
  }
  text += "M2\n";
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(text.data(), static_cast<qint64>(text.size()));
  return path;
}

TEST_F(Backplot, ShowsTheProgramsSegmentsAndHighlightsALinePickedOnEitherSide) {
  window_->show_control_tab(MainWindow::ControlTab::program);
  ASSERT_NE(mechanism(), nullptr);
  ASSERT_NE(program_view(), nullptr);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(panel->load_text(kProgram, "backplot.ngc")) << panel->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return mechanism()->program_segments() == 4; }, 10000))
      << mechanism()->program_segments() << " segments on the backplot";
  pump(100);

  // A click on the top of the arc (1150, −450 mm) picks line 4 in the program view.
  const QPointF arc_top = mechanism()->to_widget(Eigen::Vector2d(1.150, -0.450));
  QTest::mouseClick(mechanism(), Qt::LeftButton, {}, arc_top.toPoint());
  EXPECT_EQ(mechanism()->highlighted_line(), 4);
  EXPECT_EQ(program_view()->selected_line(), 4);
  // Away from the path: nothing picked there.
  EXPECT_EQ(mechanism()->line_at(mechanism()->to_widget(Eigen::Vector2d(0.2, -0.9))), 0);

  // A click on line 3 in the program view highlights it on the path.
  const QRect row = program_view()->visualRect(program_view()->model()->index(2, 0));
  QTest::mouseClick(program_view()->viewport(), Qt::LeftButton, {}, row.center());
  EXPECT_EQ(program_view()->selected_line(), 3);
  EXPECT_EQ(mechanism()->highlighted_line(), 3);

  // Zoom about the arc, then reset.
  QWheelEvent wheel(arc_top, mechanism()->mapToGlobal(arc_top), QPoint(), QPoint(0, 240),
                    Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(mechanism(), &wheel);
  EXPECT_GT(mechanism()->zoom(), 1.4);
  const QPointF arc_top_zoomed = mechanism()->to_widget(Eigen::Vector2d(1.150, -0.450));
  EXPECT_NEAR(arc_top_zoomed.x(), arc_top.x(), 1.0) << "the point under the cursor stays";
  EXPECT_NEAR(arc_top_zoomed.y(), arc_top.y(), 1.0);
  EXPECT_EQ(mechanism()->line_at(arc_top_zoomed), 4);
  // A drag pans: the path follows the cursor, and a drag that ends on the path picks nothing.
  const QPoint grab = arc_top_zoomed.toPoint();
  const QPoint drop = grab + QPoint(60, 40);
  QTest::mousePress(mechanism(), Qt::LeftButton, {}, grab);
  QTest::mouseMove(mechanism(), grab + QPoint(30, 20));
  QTest::mouseMove(mechanism(), drop);
  QTest::mouseRelease(mechanism(), Qt::LeftButton, {}, drop);
  const QPointF arc_top_panned = mechanism()->to_widget(Eigen::Vector2d(1.150, -0.450));
  EXPECT_NEAR(arc_top_panned.x(), drop.x(), 1.0) << "the path follows the drag";
  EXPECT_NEAR(arc_top_panned.y(), drop.y(), 1.0);
  EXPECT_EQ(mechanism()->line_at(arc_top_panned), 4);
  EXPECT_EQ(mechanism()->highlighted_line(), 3) << "a drag is not a click";
  EXPECT_EQ(program_view()->selected_line(), 3);
  auto* reset = mechanism()->findChild<QToolButton*>("resetView");
  ASSERT_NE(reset, nullptr);
  EXPECT_TRUE(reset->isVisible());
  reset->click();
  EXPECT_DOUBLE_EQ(mechanism()->zoom(), 1.0);
  const QPointF arc_top_reset = mechanism()->to_widget(Eigen::Vector2d(1.150, -0.450));
  EXPECT_NEAR(arc_top_reset.x(), arc_top.x(), 1.0) << "and the pan reset with it";
  EXPECT_NEAR(arc_top_reset.y(), arc_top.y(), 1.0);
}

TEST_F(Backplot, AProgramRunShowsItsPathRun) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(panel->load_text(kProgram, "backplot.ngc"));
  ASSERT_TRUE(wait_until([&] { return panel->start_button()->isEnabled(); }, 10000))
      << panel->error_text().toStdString();
  EXPECT_EQ(mechanism()->segments_run(), 0u);
  panel->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  // Beside the feed slider: the feed achieved while the program runs (its G1 asks 3000 mm/min).
  EXPECT_TRUE(wait_until([&] { return panel->motion_text().startsWith("achieved 100 %"); }, 5000))
      << panel->motion_text().toStdString();
  EXPECT_TRUE(panel->motion_text().contains("mm/min · spindle off"))
      << panel->motion_text().toStdString();
  // While it runs, the segments of the lines before the running one are drawn as run; at
  // its end all of them (until the check from the new start replaces the backplot).
  std::size_t most_run = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        most_run = std::max(most_run, mechanism()->segments_run());
        return status().program != ProgramState::running && most_run == 4u;
      },
      20000))
      << most_run << " segments drawn as run";
}

TEST_F(Backplot, RunFromLineLoadsTheProgramFromTheSelectedLine) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(panel->load_text(kProgram, "backplot.ngc"));
  ASSERT_TRUE(wait_until([&] { return panel->start_button()->isEnabled(); }, 10000))
      << panel->error_text().toStdString();
  // Line 4, the half circle: a rapid to where line 3 ends (1100, −500 mm), the arc, the rapid.
  const QRect row = program_view()->visualRect(program_view()->model()->index(3, 0));
  QTest::mouseClick(program_view()->viewport(), Qt::LeftButton, {}, row.center());
  ASSERT_EQ(program_view()->selected_line(), 4);
  panel->run_from_button()->click();
  EXPECT_EQ(panel->from_line(), 4);
  ASSERT_TRUE(wait_until(
      [&] { return panel->start_button()->isEnabled() && mechanism()->program_segments() == 3; },
      10000))
      << mechanism()->program_segments() << " segments; " << panel->error_text().toStdString();
  panel->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::ready; }, 20000));
  const StatusSnapshot s = status();
  EXPECT_EQ(s.fault, FaultCode::none);
  EXPECT_NEAR(s.setpoint[0], 1.000, 1e-9);
  EXPECT_NEAR(s.setpoint[1], -0.550, 1e-9);
  // A new program runs whole again.
  ASSERT_TRUE(panel->load_text(kProgram, "backplot.ngc"));
  EXPECT_EQ(panel->from_line(), 0);
}

TEST_F(Backplot, AMillionLineProgramLoadsWithoutBlockingTheEventLoop) {
  QTemporaryDir dir;
  const int kLines = 1000000;
  const QString path = write_long_program(dir, kLines);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  window_->show_control_tab(MainWindow::ControlTab::program);

  QElapsedTimer since_tick;
  qint64 longest_gap_ms = 0;
  int ticks = 0;
  QTimer timer;
  timer.setInterval(10);
  QObject::connect(&timer, &QTimer::timeout, [&] {
    if (since_tick.isValid()) longest_gap_ms = std::max(longest_gap_ms, since_tick.elapsed());
    since_tick.start();
    ++ticks;
  });
  QElapsedTimer clock;
  clock.start();
  timer.start();
  ASSERT_TRUE(panel->load_file(path));
  const qint64 call_ms = clock.elapsed();
  EXPECT_TRUE(panel->loading()) << "a 10^6-line program is parsed in the background";
  auto* progress = widget<QProgressBar>(*panel, "loadProgress");
  EXPECT_TRUE(progress->isVisible());
  ASSERT_TRUE(wait_until([&] { return !panel->loading(); }, 60000));
  const qint64 load_ms = clock.elapsed();
  pump(100);
  timer.stop();
  std::printf(
      "[measured] 10^6-line program: load_file returned in %lld ms, parsed in %lld ms; "
      "%d timer ticks meanwhile, longest gap %lld ms\n",
      static_cast<long long>(call_ms), static_cast<long long>(load_ms), ticks,
      static_cast<long long>(longest_gap_ms));
  EXPECT_TRUE(panel->loaded()) << panel->error_text().toStdString();
  EXPECT_EQ(program_view()->line_count(), kLines);
  EXPECT_FALSE(progress->isVisible());
  EXPECT_LT(call_ms, 500);
  EXPECT_GT(ticks, 3);
  EXPECT_LT(longest_gap_ms, 1000) << "the event loop was held";

  // The view scrolls to any line at once.
  program_view()->select_line(kLines - 1);
  EXPECT_EQ(program_view()->selected_line(), kLines - 1);
  EXPECT_EQ(program_view()->model()->data(program_view()->model()->index(kLines - 1, 0)).toString(),
            "M2");
}

TEST_F(Backplot, AParseCanBeCancelledAndLeavesNothingLoaded) {
  QTemporaryDir dir;
  const QString path = write_long_program(dir, 1000000);
  ProgramPanel* panel = widget<ProgramPanel>(*window_, "programPanel");
  window_->show_control_tab(MainWindow::ControlTab::program);
  ASSERT_TRUE(panel->load_file(path));
  ASSERT_TRUE(panel->loading());
  auto* cancel = widget<QPushButton>(*panel, "cancelLoad");
  ASSERT_TRUE(cancel->isVisible());
  cancel->click();
  EXPECT_FALSE(panel->loading());
  EXPECT_FALSE(panel->loaded());
  EXPECT_TRUE(panel->error_text().contains("cancelled")) << panel->error_text().toStdString();
  pump(500);  // the parse's late answer, if any, is dropped
  EXPECT_FALSE(panel->loaded());
  EXPECT_FALSE(panel->start_button()->isEnabled());
  // A program loaded after it is the one that counts.
  ASSERT_TRUE(panel->load_text(kProgram, "backplot.ngc"));
  EXPECT_TRUE(panel->loaded());
  EXPECT_EQ(program_view()->line_count(), 6);
}

}  // namespace
}  // namespace archi::console::testing
