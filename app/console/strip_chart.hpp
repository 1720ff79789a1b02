#pragma once
// One scrolling Qwt plot of a few channels of the console's telemetry history, decimated
// to the canvas width on every redraw, with optional ±limit lines and a zoomer for when
// the view is held still.
#include <qwt_axis_id.h>
#include <qwt_plot.h>

#include <QColor>
#include <QString>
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

  /// Draws [t0, t1] of `ring`. Autoscales the axes the zoomer does not hold.
  void show_range(const SampleRing& ring, double t0, double t1);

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
  void autoscale(QwtAxisId axis, double half_span_floor, double& current_half_span);

  std::vector<Curve> curves_;
  double limit_ = 0.0;
  double min_half_span_[2];
  double half_span_[2] = {0.0, 0.0};
  QwtPlotZoomer* zoomer_ = nullptr;
};

}  // namespace archi::console
