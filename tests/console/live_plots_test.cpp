// The live plots: every sample kept, the window followed, the view held while paused.
#include "live_plots.hpp"

#include <gtest/gtest.h>
#include <qwt_plot.h>
#include <qwt_plot_zoomer.h>
#include <qwt_text.h>

#include <QCoreApplication>
#include <cmath>

#include "qt_test_app.hpp"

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
  EXPECT_NEAR(plots.shown_time().first, 5.0, 1e-3);
  EXPECT_NEAR(plots.shown_time().second, 10.0, 1e-3);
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
  EXPECT_NEAR(plots.shown_time().second, 12.0, 1e-3) << "back to live";
}

}  // namespace
}  // namespace archi::console
