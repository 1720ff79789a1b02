// The live plots: every sample kept, the window followed, the view held while paused.
#include "live_plots.hpp"

#include <gtest/gtest.h>
#include <qwt_plot.h>
#include <qwt_plot_zoomer.h>
#include <qwt_text.h>

#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_scale_div.h>

#include <QCoreApplication>
#include <QImage>
#include <QTimer>
#include <cmath>
#include <map>

#include "qt_test_app.hpp"
#include "strip_chart.hpp"

namespace archi::console {
namespace {

void feed(LivePlots& plots, double from_s, double to_s, double dt) {
  for (double t = from_s; t < to_s - dt / 2; t += dt) {
    PlotSample s;
    s.time_s = t;
    s.force_N = {100.0 * std::sin(t), 50.0, -50.0, 300.0 * std::sin(7.0 * t)};
    s.error_x_mm = 0.1 * std::cos(t);
    plots.append(s);
  }
}

// Behind another tab (its page hidden) the plots' frame timer stops: no wake-ups, no frames.
TEST(LivePlots, ItsFrameTimerRunsOnlyWhileItIsShown) {
  testing::qt_app();
  const double dt = 0.0005;
  QWidget page;
  auto* plots = new LivePlots(750.0, dt, &page);
  page.resize(800, 500);
  const QList<QTimer*> timers = plots->findChildren<QTimer*>(Qt::FindDirectChildrenOnly);
  ASSERT_EQ(timers.size(), 1);
  QTimer* frames = timers.front();
  EXPECT_FALSE(frames->isActive()) << "never shown";
  page.show();
  EXPECT_TRUE(frames->isActive());
  page.hide();
  EXPECT_FALSE(frames->isActive());
  const std::uint64_t redraws = plots->redraws();
  feed(*plots, 0.0, 1.0, dt);
  testing::wait_until([] { return false; }, 100);
  EXPECT_EQ(plots->redraws(), redraws);
  page.show();
  EXPECT_TRUE(frames->isActive());
  EXPECT_TRUE(testing::wait_until([&] { return plots->redraws() > redraws; }, 2000));
}

TEST(LivePlots, FollowsTheNewestSamplesOverItsWindow) {
  testing::qt_app();
  const double dt = 0.0005;
  LivePlots plots(750.0, dt);
  plots.resize(1000, 600);
  plots.show();
  feed(plots, 0.0, 10.0, dt);
  EXPECT_EQ(plots.samples_received(), 20000u);
  plots.set_window(5.0);
  plots.redraw();
  // A paging axis 5 s wide: the newest sample in view, with at least the kept history.
  const auto [t0, t1] = plots.shown_time();
  EXPECT_NEAR(t1 - t0, 5.0, 1e-9);
  EXPECT_GE(t1, 10.0 - dt);
  EXPECT_LE(t0, 10.0 - StripChart::kHistoryKept * 5.0);
  plots.set_window(1.0);  // below the minimum
  EXPECT_DOUBLE_EQ(plots.window(), LivePlots::kMinWindow_s);
  plots.set_window(600.0);
  EXPECT_DOUBLE_EQ(plots.window(), LivePlots::kMaxWindow_s);
  plots.redraw();
  // 8 curves, at most four points per pixel column (and the edge neighbours).
  EXPECT_LE(plots.points_drawn(), 8u * (4u * 1000u + 8u));
  EXPECT_GT(plots.points_drawn(), 8u * 100u);
}

TEST(LivePlots, PauseHoldsTheViewWhileTheHistoryKeepsFilling) {
  testing::qt_app();
  const double dt = 0.0005;
  LivePlots plots(750.0, dt);
  plots.resize(1000, 600);
  plots.show();
  plots.set_window(5.0);
  feed(plots, 0.0, 10.0, dt);
  plots.set_paused(true);
  feed(plots, 10.0, 12.0, dt);
  plots.redraw();
  EXPECT_NEAR(plots.shown_time().second, 10.0, 1e-3) << "held";
  EXPECT_EQ(plots.samples_received(), 24000u) << "nothing lost while paused";
  // Paused, the plots zoom: the force plot's zoomer is the first on a canvas.
  const auto zoomers = plots.findChildren<QwtPlotZoomer*>();
  ASSERT_EQ(zoomers.size(), 3);
  QwtPlotZoomer* forces = nullptr;
  for (QwtPlotZoomer* z : zoomers)
    if (z->plot()->title().text() == "Drive forces") forces = z;
  ASSERT_NE(forces, nullptr);
  EXPECT_TRUE(forces->isEnabled());
  forces->zoom(QRectF(6.0, -100.0, 2.0, 200.0));
  EXPECT_NEAR(plots.shown_time().first, 6.0, 1e-9);
  EXPECT_NEAR(plots.shown_time().second, 8.0, 1e-9);
  plots.set_paused(false);
  EXPECT_FALSE(forces->isEnabled()) << "no zooming a live view";
  EXPECT_GE(plots.shown_time().second, 12.0 - dt) << "back to live";
  EXPECT_LE(plots.shown_time().first, 12.0 - StripChart::kHistoryKept * 5.0) << "back to live";
}

/// The curve's points against the ring: per pixel column of the page, the smallest and
/// largest sample are points of the curve (nothing lost), and the curve ends at the newest
/// sample and starts at or before the page (nothing stale, nothing missing at the edges).
void expect_curve_holds_every_column(const StripChart& chart, const SampleRing& ring,
                                     Channel channel, const char* when) {
  const auto curves = chart.itemList(QwtPlotItem::Rtti_PlotCurve);
  ASSERT_FALSE(curves.empty());
  const auto* series = static_cast<const QwtPlotCurve*>(curves.front())->data();
  ASSERT_GT(series->size(), 0u) << when;
  const QwtInterval page = chart.axisInterval(QwtAxis::XBottom);
  const double t0 = page.minValue(), t1 = page.maxValue();
  const double per_column = std::max(100, chart.canvas()->width()) / (t1 - t0);
  struct Extremes {
    double min = INFINITY, max = -INFINITY;
  };
  std::map<long, Extremes> samples, points;
  for (std::size_t i = ring.lower_bound(t0); i < ring.size() && ring.time(i) <= t1; ++i) {
    auto& e = samples[std::lround(std::floor((ring.time(i) - t0) * per_column))];
    e.min = std::min(e.min, ring.value(channel, i));
    e.max = std::max(e.max, ring.value(channel, i));
  }
  for (std::size_t i = 0; i < series->size(); ++i) {
    const QPointF p = series->sample(i);
    if (p.x() < t0 || p.x() > t1) continue;
    auto& e = points[std::lround(std::floor((p.x() - t0) * per_column))];
    e.min = std::min(e.min, p.y());
    e.max = std::max(e.max, p.y());
  }
  ASSERT_EQ(points.size(), samples.size()) << when << ": every column with samples is drawn";
  for (const auto& [column, e] : samples) {
    EXPECT_EQ(points[column].min, e.min) << when << ", column " << column;
    EXPECT_EQ(points[column].max, e.max) << when << ", column " << column;
  }
  EXPECT_EQ(series->sample(series->size() - 1).x(), ring.newest_time()) << when;
  EXPECT_LE(series->sample(0).x(), std::max(t0, ring.oldest_time())) << when;
}

TEST(StripChart, DrawsOnlyTheNewSamplesEachFrameAndTheWholePlotWhenItPages) {
  testing::qt_app();
  const double dt = 0.0005;
  SampleRing ring(static_cast<std::size_t>(20.0 / dt));
  StripChart chart("Test", "force (N)", "", {{Channel::force1, "F1", Qt::blue}}, 50.0, 0.0);
  chart.resize(700, 300);
  chart.show();
  QCoreApplication::processEvents();
  const double window = 2.0;
  double t = 0.0;
  int frames = 0;
  const std::uint64_t draws0 = chart.full_draws();
  while (t < 7.0) {  // 7 s at 30 frames/s over a 2 s page: several pages
    for (const double end = t + 1.0 / 30.0; t < end; t += dt) {
      PlotSample s;
      s.time_s = t;
      s.force_N[0] = 30.0 * std::sin(2.0 * t) + 10.0 * std::sin(700.0 * t);  // within ±50
      ring.append(s);
    }
    chart.follow(ring, window);
    QCoreApplication::processEvents();
    ++frames;
    expect_curve_holds_every_column(chart, ring, Channel::force1, "live");
  }
  // One whole drawing per page (0.5 s of new samples per page), not per frame.
  const auto whole = chart.full_draws() - draws0;
  EXPECT_LE(whole,
            static_cast<std::uint64_t>(7.0 / ((1.0 - StripChart::kHistoryKept) * window)) + 2);
  EXPECT_LT(whole * 5, static_cast<std::uint64_t>(frames));

  // What the frames drew into the canvas is what a whole drawing of the same page draws:
  // no stale curve left from a page before, no column missing.
  const QImage incremental = chart.canvas()->grab().toImage();
  chart.replot();
  QCoreApplication::processEvents();
  const QImage whole_plot = chart.canvas()->grab().toImage();
  ASSERT_EQ(incremental.size(), whole_plot.size());
  int differ = 0, curve = 0;
  for (int y = 0; y < incremental.height(); ++y)
    for (int x = 0; x < incremental.width(); ++x) {
      if (whole_plot.pixel(x, y) == QColor(Qt::blue).rgb()) ++curve;
      if (incremental.pixel(x, y) != whole_plot.pixel(x, y)) ++differ;
    }
  // A line drawn in pieces may step a pixel differently where two pieces join (a few per
  // page); a stale or missing stretch of curve would differ by hundreds.
  EXPECT_GT(curve, 1000);
  EXPECT_LE(differ, curve / 100) << "pixels that differ between the frames drawn and a whole "
                                    "replot, of "
                                 << curve << " pixels of curve";
}

}  // namespace
}  // namespace archi::console
