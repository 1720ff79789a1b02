// The Program tab's feed along the path and the backplot's colours at the time-optimal feed,
// checked against references built here from the planned segments and from shared/'s planner:
// the plotted planned feed is the setpoint's speed where the plot puts it (found by
// integrating |v| over time, not by the time law) and never above the line's F; the colours
// are point_limits() of the plan TOPP-RA makes for the program; on 100 N drives a fast line
// is force-bound where a slow one is bound by its F. No core: the panel only plans.
#include <qwt_plot.h>
#include <qwt_plot_curve.h>
#include <qwt_text.h>

#include <QCheckBox>
#include <QElapsedTimer>
#include <QFile>
#include <QTemporaryDir>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "archi/config/machine_config.hpp"
#include "archi/program/fastest_program.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "console_widgets.hpp"
#include "feed_limits.hpp"
#include "mechanism_view.hpp"
#include "palette.hpp"
#include "program_feed_plot.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

constexpr const char* kShippedConfig = ARCHI_SOURCE_DIR "/resources/archi.toml";
constexpr const char* kContourPocket = ARCHI_SOURCE_DIR "/resources/programs/contour-pocket.ngc";

// From the paper's start, a slow line whose F binds, then a fast one with a turn that 100 N
// drives cannot follow at its F; in exact stop (G61), so that each line is planned as a run of
// its own (blended, fastest_program() would lower the fast line's F near the slow one).
constexpr const char* kSlowThenFast =
    "G17 G21 G90 G61\n"
    "G1 X1050 Y-500 F600\n"
    "G1 X1350 Y-650 C0 F96000\n"
    "M2\n";

MachineConfig weak_config() {
  QTemporaryDir dir;
  QFile f(dir.filePath("weak.toml"));
  EXPECT_TRUE(f.open(QIODevice::WriteOnly | QIODevice::Text));
  f.write("[drives]\nforce_limit_N = 100\n");
  f.close();
  return load_machine_config(f.fileName().toStdString());
}

/// The panel and a mechanism view fed by its backplot, as the main window wires them.
struct Tab {
  explicit Tab(const MachineConfig& config) : panel(config), view(config.machine) {
    QObject::connect(&panel, &ProgramPanel::backplotChanged, &view, &MechanismView::show_program);
  }
  bool checked() {
    return wait_until([&] { return !panel.loading() && !panel.checking(); }, 60000);
  }
  void time_optimal(bool on) {
    auto* box = widget<QCheckBox>(panel, "timeOptimalFeed");
    if (box->isChecked() != on) box->click();
  }
  /// The points of the plot's curve whose title starts with `title`.
  std::vector<QPointF> curve(const QString& title) {
    std::vector<QPointF> points;
    auto* plot = widget<QwtPlot>(panel, "feedAlongPath");
    for (QwtPlotItem* item : plot->itemList(QwtPlotItem::Rtti_PlotCurve)) {
      auto* c = static_cast<QwtPlotCurve*>(item);
      if (!c->title().text().startsWith(title)) continue;
      for (int i = 0; i < static_cast<int>(c->dataSize()); ++i) points.push_back(c->sample(i));
    }
    return points;
  }
  ProgramPanel panel;
  MechanismView view;
};

Program parsed(const std::string& text) {
  ParsedProgram p = parse_program(text);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : to_string(p.error()));
  return p.ok() ? std::move(p).value() : Program{};
}

std::string file_text(const char* path) {
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::ReadOnly));
  return f.readAll().toStdString();
}

/// A segment's distance travelled against time, by integrating |v| of C (Simpson's rule).
struct Travel {
  std::vector<double> t, mm;
  explicit Travel(const Segment& s, int steps = 400) {
    t.push_back(0.0);
    mm.push_back(0.0);
    const double h = s.duration / steps;
    auto speed = [&](double at) { return 1000.0 * sample(s, at).velocity.head<2>().norm(); };
    for (int i = 0; i < steps; ++i) {
      const double a = i * h;
      mm.push_back(mm.back() + h / 6.0 * (speed(a) + 4.0 * speed(a + h / 2) + speed(a + h)));
      t.push_back(a + h);
    }
  }
  /// When the segment has travelled `d` mm.
  double time_at(double d) const {
    const auto it = std::lower_bound(mm.begin(), mm.end(), d);
    if (it == mm.begin()) return 0.0;
    if (it == mm.end()) return t.back();
    const std::size_t i = static_cast<std::size_t>(it - mm.begin());
    const double f = mm[i] > mm[i - 1] ? (d - mm[i - 1]) / (mm[i] - mm[i - 1]) : 0.0;
    return t[i - 1] + f * (t[i] - t[i - 1]);
  }
};

/// Checks every point of the plotted planned feed against the setpoint's speed where the
/// path has reached that length, and against the F (or rapid speed) of the line it is on.
void expect_planned_feed_is_the_setpoint_speed(Tab& tab, const Program& program,
                                               const ProgramCheck& check) {
  const std::vector<QPointF> planned = tab.curve("planned feed");
  ASSERT_GT(planned.size(), 10u);
  EXPECT_LE(planned.size(), 4u * kFeedColumns) << "at most four points per column";
  std::vector<double> begin_mm;  // where each segment begins on the path
  std::vector<Travel> travel;
  double at = 0.0, top = 0.0;
  for (const Segment& s : check.segments) {
    begin_mm.push_back(at);
    travel.emplace_back(s, s.profile == Profile::path ? 40 : 400);
    at += travel.back().mm.back();
  }
  for (const QPointF& p : planned) top = std::max(top, p.y());
  int checked = 0;
  double worst = 0.0;
  for (const QPointF& p : planned) {
    // Every segment whose stretch holds this length (at a join: both).
    double nearest = 1e300;
    double cap = 0.0;
    for (std::size_t k = 0; k < check.segments.size(); ++k) {
      const double length = travel[k].mm.back();
      // 0.01 mm: the integral of |v| and the path's length differ by less.
      if (!(length > 0.0) || p.x() < begin_mm[k] - 0.01 || p.x() > begin_mm[k] + length + 0.01)
        continue;
      const Segment& s = check.segments[k];
      const double t = travel[k].time_at(p.x() - begin_mm[k]);
      const double speed = 60000.0 * sample(s, t).velocity.head<2>().norm();
      nearest = std::min(nearest, std::abs(speed - p.y()));
      const Block* b = program.block_at(s.source_line);
      ASSERT_NE(b, nullptr);
      cap = std::max(cap, b->motion == Motion::rapid ? 0.5 * 60000.0 : b->feed_mm_per_min.value());
    }
    ASSERT_LT(nearest, 1e299) << "a point at " << p.x() << " mm is on no segment";
    worst = std::max(worst, nearest);
    EXPECT_LE(p.y(), cap * 1.002) << "at " << p.x() << " mm: above the line's F";
    ++checked;
  }
  std::cout << "[feed] " << checked << " points checked, worst " << worst << " mm/min of a top "
            << top << " mm/min\n";
  EXPECT_LT(worst, 0.01 * top) << "the plotted feed is the setpoint's speed there";
}

TEST(ProgramFeed, ThePlottedPlannedFeedIsTheSetpointSpeedAndNeverAboveF) {
  qt_app();
  const MachineConfig config = load_machine_config(kShippedConfig);
  const std::string text = file_text(kContourPocket);
  const Program program = parsed(text);
  for (const bool time_optimal : {false, true}) {
    SCOPED_TRACE(time_optimal ? "time-optimal feed" : "programmed feed");
    Tab tab(config);
    tab.time_optimal(time_optimal);
    ASSERT_TRUE(tab.panel.load_text(QString::fromStdString(text), "contour-pocket.ngc"));
    ASSERT_TRUE(tab.checked());
    ASSERT_TRUE(tab.panel.error_text().isEmpty()) << tab.panel.error_text().toStdString();
    MachineConfig as_panel = config;
    as_panel.path.feed_planning =
        time_optimal ? FeedPlanning::time_optimal : FeedPlanning::programmed;
    const ProgramCheck check = plan_and_check(program, kPaperMoveStart, as_panel);
    ASSERT_TRUE(check.ok) << check.error.message;
    expect_planned_feed_is_the_setpoint_speed(tab, program, check);
    // The programmed curve: F of the program's feed lines and the rapid speed, nothing else.
    for (const QPointF& p : tab.curve("programmed F")) {
      const double f = p.y();
      EXPECT_TRUE(f == 6000.0 || f == 9000.0 || f == 30000.0) << f << " mm/min";
    }
    // At the programmed feed the backplot keeps its colours.
    EXPECT_EQ(tab.view.program_limit_runs().empty(), !time_optimal);
  }
}

/// Per path point of the backplot's coloured runs, its limit (the run's last point belongs to
/// the next run, as limit_runs() counts them).
std::vector<FeedLimit> shown_limits(const MechanismView& view) {
  std::vector<FeedLimit> per_point;
  for (const LimitRun& r : view.program_limit_runs())
    for (std::size_t i = r.first; i < r.last; ++i) per_point.push_back(r.limit);
  return per_point;
}

TEST(ProgramFeed, TheBackplotIsColouredByThePlansLimits) {
  qt_app();
  const MachineConfig config = weak_config();
  ASSERT_EQ(config.machine.limits.drive_force, 100.0);
  Tab tab(config);
  tab.time_optimal(true);
  ASSERT_TRUE(tab.panel.load_text(kSlowThenFast, "slow-then-fast.ngc"));
  ASSERT_TRUE(tab.checked());
  ASSERT_TRUE(tab.panel.error_text().isEmpty()) << tab.panel.error_text().toStdString();

  // The reference: each line (a run of its own) planned by TOPP-RA within the headroom that
  // fastest_program() settled on, capped at its F.
  const Program program = parsed(kSlowThenFast);
  ProgramPlanning planning;
  planning.path = config.path;
  const FastestProgram fastest =
      fastest_program(program, kPaperMoveStart, planning, config.machine, config.control);
  ASSERT_TRUE(fastest.planned.ok());
  ASSERT_TRUE(fastest.verdict.ok) << fastest.verdict.reason;
  const PlannedProgram programmed = plan_program(program, kPaperMoveStart, planning);
  ASSERT_TRUE(programmed.ok());
  FeedHeadroom headroom;
  headroom.speed -= (headroom.force - fastest.force_headroom) / 2.0;
  headroom.force = fastest.force_headroom;
  const FeedPlanOptions options = feed_plan_options(config.machine, config.control, headroom);
  std::vector<FeedLimit> expected;
  double planned_s = 0.0;
  for (const Segment& s : programmed->segments) {
    const FeedCap cap{program.block_at(s.source_line)->feed_mm_per_min.value() / 60000.0};
    const FeedPlan plan =
        plan_time_optimal_chain(config.machine, std::span(&s, 1), std::span(&cap, 1), options);
    for (const FeedLimit l : point_limits(plan)) expected.push_back(l);
    planned_s += plan.duration + config.path.smoothing_time;
  }
  ASSERT_EQ(programmed->segments.size(), 2u);
  expected.pop_back();  // the last point bounds no stretch
  EXPECT_EQ(shown_limits(tab.view), expected);
  // What the core runs is those plans, each smoothed: as long plus the smoothing time.
  EXPECT_NEAR(fastest.planned->duration(), planned_s, 1e-3);

  // Where each limit binds: the slow line at its F, the fast one at the drive force (of the
  // feed itself, or of a feed change the core may make there).
  const ProgramFeedLimits limits = program_feed_limits(program, fastest.runs);
  std::array<double, kFeedLimits> slow{}, fast{};
  for (std::size_t i = 0; i + 1 < limits.path.size(); ++i) {
    const double length = (limits.path[i + 1] - limits.path[i]).head<2>().norm();
    auto& part = limits.path[i].x() < 1.05 - 1e-6 ? slow : fast;
    part[static_cast<std::size_t>(limits.limits[i])] += length;
  }
  auto share = [](const std::array<double, kFeedLimits>& part, FeedLimit l) {
    double total = 0.0;
    for (double v : part) total += v;
    return part[static_cast<std::size_t>(l)] / total;
  };
  std::cout << "[limits] slow line: F " << share(slow, FeedLimit::programmed_feed)
            << "; fast line: force " << share(fast, FeedLimit::drive_force) << ", under a feed "
            << "change " << share(fast, FeedLimit::feed_change) << ", F "
            << share(fast, FeedLimit::programmed_feed) << "; "
            << tab.view.program_limit_text().toStdString() << "\n";
  EXPECT_GT(share(slow, FeedLimit::programmed_feed), 0.9);
  EXPECT_GT(share(fast, FeedLimit::drive_force), 0.0);
  EXPECT_GT(share(fast, FeedLimit::drive_force) + share(fast, FeedLimit::feed_change), 0.8);
  EXPECT_TRUE(tab.view.program_limit_text().contains("drive force"))
      << tab.view.program_limit_text().toStdString();
  EXPECT_TRUE(tab.panel.status_text().contains("bound by the"))
      << tab.panel.status_text().toStdString();

  // The feed plot's strip: the same limits along the path length, end to end.
  auto* plot = widget<ProgramFeedPlot>(tab.panel, "feedAlongPath");
  const auto& strip = plot->limit_strip();
  ASSERT_FALSE(strip.empty());
  const double length_mm =
      1000.0 * (path_length(programmed->segments[0]) + path_length(programmed->segments[1]));
  EXPECT_NEAR(strip.front().from_mm, 0.0, 1e-9);
  EXPECT_NEAR(strip.back().to_mm, length_mm, 1e-6);
  std::array<double, kFeedLimits> strip_share{};
  for (std::size_t i = 0; i < strip.size(); ++i) {
    if (i > 0) {
      EXPECT_DOUBLE_EQ(strip[i].from_mm, strip[i - 1].to_mm) << "no gap, no overlap";
    }
    strip_share[static_cast<std::size_t>(strip[i].limit)] +=
        (strip[i].to_mm - strip[i].from_mm) / length_mm;
  }
  const auto shares = length_limit_shares(limits);
  for (std::size_t l = 0; l < kFeedLimits; ++l) EXPECT_NEAR(strip_share[l], shares[l], 1e-3) << l;
}

// Out to 11 mm from the start of drive 1's stroke and back: at y = −500 mm, θ = 0, drive 1
// is at q1 = x − d − √(L² − 0.5²), 0 at x = 779.2 mm; the shipped margin is 20 mm.
constexpr const char* kPastAStrokeEnd =
    "G17 G21 G90 G61\n"
    "G1 X1000 Y-500 C0 F3000\n"
    "G1 X790 Y-500 F3000\n"
    "G1 X1000 Y-500 F3000\n"
    "G1 X1200 Y-600 F3000\n"
    "M2\n";

TEST(ProgramFeed, TheBackplotMarksWhereThePathPassesWithinTheWorkspaceMargin) {
  qt_app();
  const MachineConfig config = load_machine_config(kShippedConfig);
  ASSERT_EQ(config.near.stroke, 0.020);
  const double q1_zero = config.machine.geometry.half_width +
                         std::sqrt(std::pow(config.machine.geometry.arm_length[0], 2) - 0.25);
  for (const bool time_optimal : {false, true}) {
    SCOPED_TRACE(time_optimal ? "time-optimal feed" : "programmed feed");
    Tab tab(config);
    tab.time_optimal(time_optimal);
    ASSERT_TRUE(tab.panel.load_text(kPastAStrokeEnd, "past-a-stroke-end.ngc"));
    ASSERT_TRUE(tab.checked());
    ASSERT_TRUE(tab.panel.error_text().isEmpty()) << tab.panel.error_text().toStdString();

    // One stretch, out to the turn and back, bound by drive 1's stroke, nowhere else.
    const std::vector<NearStretch>& near = tab.view.program_near();
    ASSERT_EQ(near.size(), 1u);
    const NearStretch& s = near.front();
    EXPECT_EQ(s.limit, NearLimit::stroke);
    EXPECT_EQ(s.line, 3);
    EXPECT_NEAR(s.used, 1.0 - (0.790 - q1_zero) / 0.020, 1e-6);
    for (const Pose& x : s.points) {
      EXPECT_LT(x.x(), q1_zero + 0.020 + 0.0011) << "beyond the margin and one step";
      EXPECT_NEAR(x.y(), -0.5, 1e-9);
    }
    EXPECT_TRUE(tab.view.near_text().contains("drive 1 10.8 mm from the end of its stroke"))
        << tab.view.near_text().toStdString();
    EXPECT_TRUE(tab.panel.status_text().contains("within the workspace margin at line 3"))
        << tab.panel.status_text().toStdString();

    // On the drawing: the margin's colour around those points, none elsewhere on the path.
    tab.view.resize(1000, 520);
    tab.view.fit_program();
    const QImage image = tab.view.grab().toImage();
    std::vector<QPointF> at;
    for (const Pose& x : s.points) at.push_back(tab.view.to_widget(x.head<2>()));
    QRectF around;  // the whole program's path on the drawing
    for (const Pose& x : {Pose(0.95, -0.5, 0.0), Pose(0.79, -0.5, 0.0), Pose(1.2, -0.6, 0.0)})
      around |= QRectF(tab.view.to_widget(x.head<2>()), QSizeF(1, 1));
    around.adjust(-12, -12, 12, 12);
    int marked = 0, astray = 0;
    for (int py = static_cast<int>(around.top()); py < around.bottom(); ++py)
      for (int px = static_cast<int>(around.left()); px < around.right(); ++px) {
        if (QColor(image.pixel(px, py)) != near_limit_color()) continue;
        double d = 1e9;
        for (const QPointF& p : at) d = std::min(d, QLineF(p, QPointF(px, py)).length());
        ++(d <= 8.0 ? marked : astray);
      }
    EXPECT_GT(marked, 40) << "the stretch is drawn in the margin's colour";
    EXPECT_EQ(astray, 0) << "and nothing else is";
    EXPECT_TRUE(tab.view.tooltip_at(at[at.size() / 2]).contains("drive 1"))
        << tab.view.tooltip_at(at[at.size() / 2]).toStdString();
    EXPECT_FALSE(tab.view.tooltip_at(tab.view.to_widget(Eigen::Vector2d(1.1, -0.55)))
                     .contains("workspace margin"));
  }
}

// 80 times out towards the start of drive 1's stroke and back, 10 times to each of x = 790,
// 791, ... 797 mm (10.8 to 17.8 mm from it): 80 stretches within the margin.
std::string eighty_excursions() {
  std::string text = "G17 G21 G90 G61\nG1 X1000 Y-500 C0 F3000\n";
  for (int k = 0; k < 80; ++k)
    text += "G1 X" + std::to_string(790 + k % 8) + " Y-500\nG1 X1000 Y-500\n";
  return text + "M2\n";
}

TEST(ProgramFeed, TheProgramTabKeepsTheStretchesNearestALimitAndSaysHowManyMoreThereWere) {
  qt_app();
  const MachineConfig config = load_machine_config(kShippedConfig);
  const double q1_zero = config.machine.geometry.half_width +
                         std::sqrt(std::pow(config.machine.geometry.arm_length[0], 2) - 0.25);
  const double used_at_797 = 1.0 - (0.797 - q1_zero) / config.near.stroke;
  for (const bool time_optimal : {false, true}) {
    SCOPED_TRACE(time_optimal ? "time-optimal feed" : "programmed feed");
    Tab tab(config);
    tab.time_optimal(time_optimal);
    ASSERT_TRUE(tab.panel.load_text(QString::fromStdString(eighty_excursions()), "80.ngc"));
    ASSERT_TRUE(tab.checked());
    ASSERT_TRUE(tab.panel.error_text().isEmpty()) << tab.panel.error_text().toStdString();
    const std::vector<NearStretch>& near = tab.view.program_near();
    ASSERT_EQ(near.size(), kMostNearStretches);
    for (std::size_t k = 0; k < near.size(); ++k) {
      EXPECT_GT(near[k].used, used_at_797 + 1e-6) << "the nearest kept: none of the farthest";
      if (k > 0) {
        EXPECT_GT(near[k].line, near[k - 1].line) << "in path order";
      }
    }
    EXPECT_TRUE(tab.panel.status_text().contains("(the 64 nearest stretches drawn, 16 more not)"))
        << tab.panel.status_text().toStdString();
    EXPECT_TRUE(tab.view.near_text().contains("16 stretches farther from their limit not drawn"))
        << tab.view.near_text().toStdString();
  }
}

// On the drawing, at the programmed feed: a G0 dashed (ink broken along it), a G1 solid (ink
// all along), a G2 as an arc (ink at its top, 50 mm off its chord, none on the chord). Ink is
// where the view with the program differs from the same view with the program cleared.
TEST(ProgramFeed, TheBackplotDrawsRapidsDashedFeedsSolidAndArcsAsArcs) {
  qt_app();
  Tab tab(load_machine_config(kShippedConfig));
  tab.time_optimal(false);
  tab.panel.set_start(Pose(0.95, -0.5, 0.0));
  ASSERT_TRUE(
      tab.panel.load_text("G21 G90 G61\nG0 X1000 Y-500\nG1 X1100 Y-500 F3000\n"
                          "G2 X1200 Y-500 I50 J0\nG0 X1000 Y-550\nM2\n",
                          "rapid-feed-arc.ngc"));
  ASSERT_TRUE(tab.checked());
  ASSERT_TRUE(tab.panel.error_text().isEmpty()) << tab.panel.error_text().toStdString();
  tab.view.resize(1000, 520);
  tab.view.fit_program();
  const QImage with = tab.view.grab().toImage();
  tab.view.show_program({});
  const QImage without = tab.view.grab().toImage();
  const auto ink = [&](double x_mm, double y_mm) {
    const QPoint at = tab.view.to_widget(Eigen::Vector2d(x_mm, y_mm) / 1000.0).toPoint();
    return with.pixel(at) != without.pixel(at);
  };
  // Along the middle of each straight move, one sample per 0.1 mm (under a pixel).
  const auto breaks_along = [&](Eigen::Vector2d a, Eigen::Vector2d b, int* inked) {
    int breaks = 0;
    bool last = true;
    *inked = 0;
    for (int i = 0; i <= 1000; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (0.2 + 0.6 * i / 1000.0);
      const bool now = ink(p.x(), p.y());
      *inked += now ? 1 : 0;
      breaks += (last && !now) ? 1 : 0;
      last = now;
    }
    return breaks;
  };
  int inked = 0;
  EXPECT_EQ(breaks_along({1000, -500}, {1100, -500}, &inked), 0) << "the G1 is solid";
  EXPECT_EQ(inked, 1001);
  EXPECT_GE(breaks_along({1200, -500}, {1000, -550}, &inked), 5) << "the last G0 is dashed";
  EXPECT_GT(inked, 400) << "and drawn";
  EXPECT_TRUE(ink(1150, -450)) << "the G2's top, on the arc";
  EXPECT_FALSE(ink(1150, -500)) << "nothing on its chord";
}

// The plans the backplot draws (FastestProgram::runs) are those the motion was made from:
// each run's motion is its plan smoothed, as long plus the smoothing time, so the plans'
// durations add up to the motion's, on blended runs with arcs, rapids and F changes
// (contour-pocket.ngc, and the slow then fast lines blended) on both drives, also where the
// weak drives made fastest_program() plan again within a lower headroom.
TEST(ProgramFeed, ThePlansDrawnAddUpToTheMotionRun) {
  const std::string blended =
      "G17 G21 G90 G64\n"
      "G1 X1050 Y-500 F600\n"
      "G1 X1250 Y-560 F60000\n"
      "M2\n";
  for (const std::string& text : {file_text(kContourPocket), blended})
    for (const MachineConfig& config : {load_machine_config(kShippedConfig), weak_config()}) {
      SCOPED_TRACE(config.machine.limits.drive_force);
      const Program program = parsed(text);
      ProgramPlanning planning;
      planning.path = config.path;
      const FastestProgram fastest =
          fastest_program(program, kPaperMoveStart, planning, config.machine, config.control);
      ASSERT_TRUE(fastest.planned.ok());
      double planned_s = 0.0;
      for (const FeedRun& run : fastest.runs)
        planned_s += run.plan.duration + config.path.smoothing_time;
      double dwells_s = 0.0;  // segments that do not move are run as programmed
      for (const Segment& s : fastest.planned->segments)
        if (path_length(s) == 0.0 && s.end.z() == s.start.z()) dwells_s += s.duration;
      std::cout << "[plans] " << config.machine.limits.drive_force << " N: " << fastest.runs.size()
                << " runs within " << fastest.force_headroom << " of the force limit, " << planned_s
                << " s planned + " << dwells_s << " s dwells; motion "
                << fastest.planned->duration() << " s\n";
      EXPECT_GE(fastest.runs.size(), 1u);
      EXPECT_NEAR(planned_s + dwells_s, fastest.planned->duration(), 1e-3);
      // Every grid point is placed on the run's own path.
      const ProgramFeedLimits limits = program_feed_limits(program, fastest.runs);
      std::size_t points = 0;
      for (const FeedRun& run : fastest.runs) points += run.plan.points.size();
      EXPECT_EQ(limits.path.size(), points);
    }
}

// 10⁵ short lines (a dense CAM contour) reduce to at most four points per column, in time
// for a background check (printed: the cost per segment).
TEST(ProgramFeed, HundredThousandSegmentsReduceToAFewPointsPerColumn) {
  std::string text = "G21 G90 G61\n";
  constexpr int kLines = 100000;
  for (int i = 1; i <= kLines; ++i)
    text += "G1 X" + std::to_string(1100.0 + 0.001 * i) + " Y-550 F" +
            std::to_string(i % 2 == 0 ? 600 : 1200) + "\n";
  text += "M2\n";
  const Program program = parsed(text);
  std::vector<Segment> segments;
  for (int i = 1; i <= kLines; ++i) {
    const double x0 = 1.1 + 1e-6 * (i - 1), x1 = 1.1 + 1e-6 * i;
    Segment s = line_segment(Pose(x0, -0.55, 0.0), Pose(x1, -0.55, 0.0), 1e-3, Profile::sine_ramp);
    s.source_line = i + 1;
    segments.push_back(s);
  }
  QElapsedTimer clock;
  clock.start();
  const FeedAlongPath feed = feed_along_path(program, segments, ProgramPlanning{});
  const double ms = static_cast<double>(clock.nsecsElapsed()) / 1e6;
  std::cout << "[feed] " << kLines << " segments in " << ms << " ms (" << 1e3 * ms / kLines
            << " µs a segment): " << feed.planned.size() << " planned, " << feed.programmed.size()
            << " programmed points\n";
  EXPECT_NEAR(feed.length_mm, 100.0, 1e-6);
  EXPECT_LE(feed.planned.size(), 4u * kFeedColumns);
  EXPECT_LE(feed.programmed.size(), 4u * kFeedColumns);
  // Every column keeps its extremes: each segment stops (0) and peaks at 1.5 × its average.
  const auto [low, high] =
      std::minmax_element(feed.planned.feed_mm_min.begin(), feed.planned.feed_mm_min.end());
  EXPECT_EQ(*low, 0.0);
  EXPECT_NEAR(*high, 1.5 * 60.0, 1e-6) << "1 µm in 1 ms: 60 mm/min on average";
}

}  // namespace
}  // namespace archi::console::testing
