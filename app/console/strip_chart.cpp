#include "strip_chart.hpp"

#include <qwt_legend.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_marker.h>
#include <qwt_plot_zoomer.h>
#include <qwt_scale_draw.h>
#include <qwt_scale_widget.h>
#include <qwt_text.h>

#include <QPen>
#include <algorithm>
#include <cmath>

namespace archi::console {
namespace {

QwtText small_title(const QString& text, int point_size) {
  QwtText t(text);
  QFont f = t.font();
  f.setPointSize(point_size);
  t.setFont(f);
  return t;
}

/// The next "nice" value ≥ v: 1, 2 or 5 times a power of ten.
double nice_ceiling(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v) return m * p;
  return 10.0 * p;
}

}  // namespace

StripChart::StripChart(const QString& title, const QString& left_title, const QString& right_title,
                       std::vector<CurveSpec> curves, double min_half_span_left,
                       double min_half_span_right, QWidget* parent)
    : QwtPlot(parent), min_half_span_{min_half_span_left, min_half_span_right} {
  setTitle(small_title(title, 10));
  setCanvasBackground(Qt::white);
  setAutoFillBackground(true);  // opaque: a scrolling axis repaints the plot, not the tab frame
  auto* canvas = new QwtPlotCanvas();
  canvas->setFrameStyle(QFrame::Box | QFrame::Plain);
  canvas->setLineWidth(1);
  canvas->setPaintAttribute(QwtPlotCanvas::ImmediatePaint, true);
  // Every frame is a full replot: a backing store would only add a copy of the canvas.
  canvas->setPaintAttribute(QwtPlotCanvas::BackingStore, false);
  setCanvas(canvas);
  setAxisTitle(QwtAxis::XBottom, small_title("core time (s)", 9));
  setAxisTitle(QwtAxis::YLeft, small_title(left_title, 9));
  if (!right_title.isEmpty()) {
    setAxisVisible(QwtAxis::YRight, true);
    setAxisTitle(QwtAxis::YRight, small_title(right_title, 9));
  }
  QFont axis_font = font();
  axis_font.setPointSize(8);
  for (QwtAxisId a : {QwtAxis::XBottom, QwtAxis::YLeft, QwtAxis::YRight}) setAxisFont(a, axis_font);

  auto* grid = new QwtPlotGrid();
  // Solid: a dotted pen goes through the stroker, many times slower to draw every frame.
  grid->setMajorPen(QColor(0, 0, 0, 22), 0.0, Qt::SolidLine);
  grid->attach(this);

  for (CurveSpec& spec : curves) {
    Curve c{spec, new QwtPlotCurve(spec.title), {}};
    c.item->setPen(spec.color, 1.0);  // 1 px: the raster engine's fast line path
    c.item->setYAxis(spec.axis);
    c.item->setPaintAttribute(QwtPlotCurve::FilterPoints, false);  // decimated already
    // The y axes always hold the data (autoscale) and the x range is the data's: clipping
    // each polygon to the canvas every frame would find nothing to cut.
    c.item->setPaintAttribute(QwtPlotCurve::ClipPolygons, false);
    c.item->attach(this);
    curves_.push_back(std::move(c));
  }
  auto* legend = new QwtLegend();
  QFont legend_font = font();
  legend_font.setPointSize(8);
  legend->setFont(legend_font);
  insertLegend(legend, QwtPlot::RightLegend);
  setAutoReplot(false);
  // Qwt's own minimum grows with the tick labels; a live plot may be short.
  setMinimumSize(240, 140);
  for (QwtAxisId a : {QwtAxis::YLeft, QwtAxis::YRight}) setAxisMaxMajor(a, 5);
  // Fixed axis extents: a scrolling time axis or a new y label width must not lay the plot
  // out again every frame.
  for (QwtAxisId a : {QwtAxis::YLeft, QwtAxis::YRight})
    axisScaleDraw(a)->setMinimumExtent(QFontMetrics(axis_font).horizontalAdvance("−0000.0") + 8);
  axisWidget(QwtAxis::XBottom)->setMinBorderDist(24, 24);
}

void StripChart::add_limit_lines(double limit, const QString& unit) {
  limit_ = limit;
  for (double sign : {1.0, -1.0}) {
    auto* m = new QwtPlotMarker();
    m->setLineStyle(QwtPlotMarker::HLine);
    m->setYValue(sign * limit);
    m->setLinePen(QColor(190, 0, 0), 1.5, Qt::DashLine);
    m->setLabel(
        small_title(QString("%1%2 %3 limit").arg(sign > 0 ? "+" : "−").arg(limit).arg(unit), 8));
    m->setLabelAlignment(Qt::AlignLeft | (sign > 0 ? Qt::AlignTop : Qt::AlignBottom));
    m->attach(this);
  }
}

void StripChart::show_range(const SampleRing& ring, double t0, double t1) {
  const int columns = std::max(100, canvas()->width());
  for (Curve& c : curves_) {
    decimate_min_max(ring, c.spec.channel, t0, t1, columns, c.data);
    c.item->setRawSamples(c.data.t.data(), c.data.v.data(), static_cast<int>(c.data.t.size()));
  }
  if (!zoomed()) {
    setAxisScale(QwtAxis::XBottom, t0, t1);
    autoscale(QwtAxis::YLeft, min_half_span_[0], half_span_[0]);
  }
  if (isAxisVisible(QwtAxis::YRight)) autoscale(QwtAxis::YRight, min_half_span_[1], half_span_[1]);
  replot();
}

void StripChart::autoscale(QwtAxisId axis, double half_span_floor, double& current) {
  double peak = 0.0;
  for (const Curve& c : curves_)
    if (c.spec.axis == axis && !c.data.empty())
      peak = std::max({peak, std::abs(c.data.min), std::abs(c.data.max)});
  double want = nice_ceiling(std::max(half_span_floor, 1.1 * peak));
  if (axis == QwtAxis::YLeft && limit_ > 0.0 && want > 0.75 * limit_)
    want = std::max(want, 1.1 * limit_);  // near the limit: show it
  // Grow at once, shrink only when the data uses less than a third: a steady axis.
  if (want > current || want < current / 3.0) current = want;
  setAxisScale(axis, -current, current);
}

void StripChart::set_zoom_enabled(bool on) {
  if (on && !zoomer_) {
    zoomer_ = new QwtPlotZoomer(QwtAxis::XBottom, QwtAxis::YLeft, canvas());
    zoomer_->setRubberBandPen(QPen(Qt::darkBlue, 1, Qt::DashLine));
    zoomer_->setTrackerMode(QwtPicker::AlwaysOn);
    connect(zoomer_, &QwtPlotZoomer::zoomed, this, [this] { emit zoomChanged(); });
  }
  if (!zoomer_) return;
  if (on)
    zoomer_->setZoomBase(false);
  else
    zoomer_->zoom(0);
  zoomer_->setEnabled(on);
  zoomer_->setTrackerMode(on ? QwtPicker::AlwaysOn : QwtPicker::AlwaysOff);
}

bool StripChart::zoomed() const {
  return zoomer_ && zoomer_->isEnabled() && zoomer_->zoomRectIndex() > 0;
}

std::size_t StripChart::points_drawn() const {
  std::size_t n = 0;
  for (const Curve& c : curves_) n += c.data.t.size();
  return n;
}

}  // namespace archi::console
