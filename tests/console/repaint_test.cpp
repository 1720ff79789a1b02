// What the console does not do again when nothing it shows changed: the Move and Program tabs
// do not check a move or a program they checked before (the machine at rest back where it
// was), the workspace map does not map an angle again (workspace_map_test), a force gauge does
// not repaint for a change below its pipe's pixel, the mechanism view does not repaint for a
// pose that moved less than half a pixel, nor draw its whole backplot again as a program runs.
// Each counted where it happens (no timing).
#include <qwt_thermo.h>

#include <QEvent>
#include <QLabel>
#include <map>

#include <gtest/gtest.h>

#include "archi/config/machine_config.hpp"
#include "archi/model/kinematics.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "force_gauges.hpp"
#include "mechanism_view.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

/// Counts the paint events each widget receives.
class Paints : public QObject {
 public:
  bool eventFilter(QObject* o, QEvent* e) override {
    if (e->type() == QEvent::Paint) ++count[o];
    return false;
  }
  std::map<QObject*, int> count;
};

TEST(Light, AMoveCheckedBeforeIsNotCheckedAgain) {
  qt_app();
  MovePlanner planner{MachineConfig{}};
  ASSERT_TRUE(wait_until([&] { return !planner.checking(); }, 30000));
  planner.set_target(kPaperMoveEnd);
  const Pose there(1.05, -0.55, radians(45.0));
  for (const Pose& from : {kPaperMoveStart, there}) {
    planner.set_start(from);
    ASSERT_TRUE(wait_until([&] { return !planner.checking(); }, 30000));
    ASSERT_TRUE(planner.plan()) << planner.verdict().toStdString();
  }
  const std::uint64_t checks = planner.checks_run();
  const QString verdict_there = planner.verdict();
  // Back and forth between the two: the same verdicts, none checked again.
  for (int i = 0; i < 3; ++i) {
    planner.set_start(kPaperMoveStart);
    EXPECT_FALSE(planner.checking()) << "a verdict kept is shown at once";
    ASSERT_TRUE(planner.plan());
    EXPECT_NEAR(planner.plan()->duration_s, kPaperMoveDuration, 1e-12);
    planner.set_start(there);
    EXPECT_FALSE(planner.checking());
    EXPECT_EQ(planner.verdict(), verdict_there);
  }
  EXPECT_EQ(planner.checks_run(), checks);
  // Anything else that the verdict depends on is checked anew.
  planner.set_strategy(Strategy::two_arm, 10.0);
  EXPECT_TRUE(planner.checking());
  ASSERT_TRUE(wait_until([&] { return !planner.checking(); }, 30000));
  EXPECT_EQ(planner.checks_run(), checks + 1);
  planner.set_start(Pose(1.1, -0.6, 0.2));
  EXPECT_TRUE(planner.checking());
  ASSERT_TRUE(wait_until([&] { return !planner.checking(); }, 30000));
  EXPECT_EQ(planner.checks_run(), checks + 2);
}

TEST(Light, AProgramCheckedBeforeFromTheSameStartIsNotCheckedAgain) {
  qt_app();
  ProgramPanel panel{MachineConfig{}};
  auto done = [&] {
    return wait_until([&] { return !panel.loading() && !panel.checking(); }, 30000);
  };
  ASSERT_TRUE(panel.load_text("G17 G21 G90\nG1 X1100 Y-550 C30 F3000\nG1 X1200 Y-600\nM2\n",
                              "two-lines.ngc"));
  ASSERT_TRUE(done());
  const Pose there(1.05, -0.55, radians(45.0));
  QString status_there;
  for (const Pose& from : {there, kPaperMoveStart}) {
    panel.set_start(from);
    ASSERT_TRUE(done());
    ASSERT_TRUE(panel.checked_plan(from)) << panel.status_text().toStdString();
    if (from == there) status_there = panel.status_text();
  }
  const std::uint64_t checks = panel.checks_run();
  for (int i = 0; i < 3; ++i) {
    panel.set_start(there);
    EXPECT_FALSE(panel.checking()) << "a result kept is shown at once";
    EXPECT_EQ(panel.status_text(), status_there);
    EXPECT_TRUE(panel.checked_plan(there));
    panel.set_start(kPaperMoveStart);
    EXPECT_FALSE(panel.checking());
    EXPECT_TRUE(panel.checked_plan(kPaperMoveStart));
  }
  EXPECT_EQ(panel.checks_run(), checks);
  panel.set_strategy(Strategy::two_arm, 10.0);  // anything else it depends on: checked anew
  EXPECT_TRUE(panel.checking());
  ASSERT_TRUE(done());
  EXPECT_EQ(panel.checks_run(), checks + 1);
}

TEST(Light, AForceGaugeRepaintsOnlyWhenItsPipeOrFigureChanges) {
  qt_app();
  ForceGauges gauges(750.0);
  gauges.resize(220, 400);
  gauges.show();
  Paints paints;
  const QList<QwtThermo*> thermos = gauges.findChildren<QwtThermo*>();
  ASSERT_EQ(thermos.size(), 4);
  for (QwtThermo* t : thermos) t->installEventFilter(&paints);
  auto settle = [] { wait_until([] { return false; }, 60); };
  gauges.show_forces({100.0, 200.0, 300.0, 400.0});
  settle();
  paints.count.clear();
  const std::uint64_t changes = gauges.pipe_changes();
  // 0.2 N is far below a pixel (825 N over a few hundred pixels): nothing to draw again.
  for (int i = 0; i < 10; ++i) {
    const double tremble = i % 2 ? 0.2 : 0.0;
    gauges.show_forces({100.0 + tremble, 200.0 - tremble, 300.0 + tremble, 400.0});
    settle();
  }
  EXPECT_EQ(gauges.pipe_changes(), changes);
  for (QwtThermo* t : thermos) EXPECT_EQ(paints.count[t], 0) << "a gauge repainted";
  for (int d = 0; d < 4; ++d) EXPECT_NEAR(gauges.shown(d), 100.0 * (d + 1), 3.0);
  // A real change is drawn, on that gauge only.
  gauges.show_forces({100.0, 200.0, 500.0, 400.0});
  settle();
  EXPECT_EQ(gauges.pipe_changes(), changes + 1);
  EXPECT_NEAR(gauges.shown(2), 500.0, 3.0);
  // Above the alarm level is shown above it, whatever a pixel rounds to.
  gauges.show_forces({100.0, 200.0, 750.01, 400.0});
  EXPECT_GE(gauges.shown(2), 750.0);
  gauges.show_forces({100.0, 200.0, 749.99, 400.0});
  EXPECT_LT(gauges.shown(2), 750.0);
}

TEST(Light, TheMechanismViewRepaintsOnlyWhatMovedByHalfAPixel) {
  qt_app();
  const Machine m;
  MechanismView view(m);
  view.resize(760, 420);
  view.show();
  Paints paints;
  view.installEventFilter(&paints);
  auto state = [&](const Pose& x) {
    view.show_state(x, *inverse_kinematics(m.geometry, x), x);
    wait_until([] { return false; }, 40);
  };
  state(kPaperMoveStart);
  const std::uint64_t whole = view.state_repaints(), readout = view.readout_repaints();
  paints.count.clear();
  // 1 µm: less than a pixel and less than the readout's 0.1 mm: nothing.
  for (int i = 0; i < 5; ++i) state(kPaperMoveStart + Pose(i % 2 ? 1e-6 : 0.0, 0.0, 0.0));
  EXPECT_EQ(view.state_repaints(), whole);
  EXPECT_EQ(view.readout_repaints(), readout);
  EXPECT_EQ(paints.count[&view], 0);
  // Ten steps of 0.1 mm, 1 mm in all (a pixel is some 3 mm here): each changes the readout's
  // figures and nothing else, and repaints the readout alone.
  for (int i = 1; i <= 10; ++i) state(kPaperMoveStart + Pose(0.0001 * i, 0.0, 0.0));
  EXPECT_EQ(view.state_repaints(), whole);
  EXPECT_EQ(view.readout_repaints(), readout + 10);
  EXPECT_EQ(paints.count[&view], 10);
  // 3 mm from where it was drawn: the whole view.
  state(kPaperMoveStart + Pose(0.003, 0.0, 0.0));
  EXPECT_EQ(view.state_repaints(), whole + 1);
}

TEST(Light, AsAProgramRunsTheBackplotDrawsOnlyThePartNewlyRun) {
  qt_app();
  const Machine m;
  MechanismView view(m);
  view.resize(760, 420);
  view.show();
  // Two turns of a circle R0.1 m about the paper's start, 400 chords, one program line each:
  // the second turn runs over the first, as a long program's passes do.
  Backplot plot;
  const Eigen::Vector2d c(kPaperMoveStart.x(), kPaperMoveStart.y());
  auto on_circle = [&](int k) {
    const double a = 2.0 * kPi * k / 200.0;
    return Pose(c.x() + 0.1 * std::cos(a), c.y() + 0.1 * std::sin(a), kPaperMoveStart.z());
  };
  for (int k = 0; k < 400; ++k) {
    Segment s;
    s.start = on_circle(k);
    s.end = on_circle(k + 1);
    s.duration = 0.01;
    s.source_line = k + 1;
    plot.segments.push_back(s);
  }
  view.show_program(plot);
  view.fit_program();
  auto settle = [] { wait_until([] { return false; }, 300); };  // past the 250 ms between draws
  settle();
  const QImage not_run = view.grab().toImage();
  const std::uint64_t draws = view.backplot_draws();
  for (int line = 50; line <= 350; line += 60) {
    view.show_program_progress(line, true);
    settle();
  }
  EXPECT_EQ(view.backplot_draws(), draws) << "the whole backplot was drawn again as it ran";
  const QImage ran = view.grab().toImage();
  // The same progress drawn whole (a resize draws the layer again) looks the same.
  view.resize(761, 420);
  settle();
  view.resize(760, 420);
  settle();
  const QImage whole = view.grab().toImage();
  EXPECT_GT(view.backplot_draws(), draws);
  ASSERT_EQ(ran.size(), whole.size());
  // Pixels whose colours are further apart than a quarter of the way from the feed's blue
  // to the part run's green: an antialiased edge drawn twice is not counted, a stroke is.
  auto pixels_apart = [](const QImage& a, const QImage& b) {
    int n = 0;
    for (int y = 0; y < a.height(); ++y) {
      for (int x = 0; x < a.width(); ++x) {
        const QColor p = a.pixelColor(x, y), q = b.pixelColor(x, y);
        const int dr = p.red() - q.red(), dg = p.green() - q.green(), db = p.blue() - q.blue();
        n += dr * dr + dg * dg + db * db > 90 * 90;
      }
    }
    return n;
  };
  const int run_drawn = pixels_apart(not_run, whole);
  const int differ = pixels_apart(ran, whole);
  EXPECT_GT(run_drawn, 200) << "the part run is drawn in its own colour";
  EXPECT_LT(differ, run_drawn / 20) << "the part run, drawn piece by piece, is not as drawn whole";
}

}  // namespace
}  // namespace archi::console::testing
