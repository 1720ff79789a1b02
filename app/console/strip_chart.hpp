#pragma once
// One Qwt plot of a few channels of the console's telemetry history, decimated to the canvas
// width, with optional ±limit lines and a zoomer for when the view is held still. Live, its
// time axis pages: each frame draws only the samples that came since the last one into the
// canvas's backing store; the whole plot is drawn again only when the axis pages, a y axis
// has to grow, or the canvas changes size.
#include <qwt_axis_id.h>
#include <qwt_plot.h>

#include <QColor>
#include <QString>
#include <cstdint>
#include <vector>

#include "min_max_decimation.hpp"
#include "sample_ring.hpp"

class QwtPlotCurve;
class QwtPlotZoomer;

namespace archi::console {

struct CurveSpec {
  Channel channel;
  QString title;
  QColor color;
  QwtAxisId axis = QwtAxis::YLeft;
};

class StripChart : public QwtPlot {
  Q_OBJECT
 public:
  /// `min_half_span`: the y axes never show less than ±this (left, right), so noise around
  /// zero does not fill the plot.
  StripChart(const QString& title, const QString& left_title, const QString& right_title,
             std::vector<CurveSpec> curves, double min_half_span_left, double min_half_span_right,
             QWidget* parent = nullptr);

  /// Horizontal lines at ±limit on the left axis, kept in view once the data nears them.
  void add_limit_lines(double limit, const QString& unit);

  /// Draws [t0, t1] of `ring` whole. Autoscales the axes the zoomer does not hold.
  void show_range(const SampleRing& ring, double t0, double t1);

  /// Live: shows the newest samples of `ring` on a time axis `window` wide. When the newest
  /// sample passes the axis's end, the axis pages so that the last kHistoryKept of the
  /// window stays in view. In between, only the new samples are decimated and drawn.
  void follow(const SampleRing& ring, double window);
  static constexpr double kHistoryKept = 0.75;

  /// Full replots since construction (pages, y axes grown, held views), for the tests.
  std::uint64_t full_draws() const { return full_draws_; }

  /// Zooming by mouse (when the view is paused): the current view becomes the zoom base.
  void set_zoom_enabled(bool on);
  bool zoomed() const;

  /// Points drawn by the last show_range, over all curves (for the decimation tests).
  std::size_t points_drawn() const;

 signals:
  /// The operator zoomed: the owner should redraw from its (held) history.
  void zoomChanged();

 private:
  struct Curve {
    CurveSpec spec;
    QwtPlotCurve* item = nullptr;
    DecimatedCurve data;
  };
  int columns() const;
  /// Whether the page `follow` draws on still holds the curves' last points.
  bool page_continues(const SampleRing& ring, double window) const;
  void draw_new_samples(const SampleRing& ring);
  void draw_whole(const SampleRing& ring, double t0, double t1);
  /// Sets a y axis's span from the data drawn: grows at once, shrinks when the data uses
  /// less than a third (if `may_shrink`). Returns whether the span changed.
  bool autoscale(QwtAxisId axis, bool may_shrink);

  std::vector<Curve> curves_;
  double limit_ = 0.0;
  double min_half_span_[2];
  double half_span_[2] = {0.0, 0.0};
  QwtPlotZoomer* zoomer_ = nullptr;
  struct Page {
    bool live = false;  ///< false: a held view (show_range), `follow` starts a page
    double t0 = 0.0, t1 = 0.0;
    int columns = 0;
  } page_;
  std::uint64_t full_draws_ = 0;
};

}  // namespace archi::console
