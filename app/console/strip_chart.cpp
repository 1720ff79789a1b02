#include "strip_chart.hpp"

#include <qwt_legend.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_marker.h>
#include <qwt_plot_zoomer.h>
#include <qwt_scale_draw.h>
#include <qwt_scale_map.h>
#include <qwt_scale_widget.h>
#include <qwt_text.h>

#include <QPainter>
#include <QPen>
#include <QPixmap>
#include <algorithm>
#include <cmath>

#include "plot_text.hpp"

namespace archi::console {
namespace {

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
  setTitle(small_text(title, 10));
  setCanvasBackground(Qt::white);
  setAutoFillBackground(true);  // opaque: a scrolling axis repaints the plot, not the tab frame
  auto* canvas = new QwtPlotCanvas();
  canvas->setFrameStyle(QFrame::Box | QFrame::Plain);
  canvas->setLineWidth(1);
  canvas->setPaintAttribute(QwtPlotCanvas::ImmediatePaint, true);
  // The backing store holds the page drawn so far; follow() adds each frame's new samples.
  canvas->setPaintAttribute(QwtPlotCanvas::BackingStore, true);
  setCanvas(canvas);
  setAxisTitle(QwtAxis::XBottom, small_text("core time (s)", 9));
  setAxisTitle(QwtAxis::YLeft, small_text(left_title, 9));
  if (!right_title.isEmpty()) {
    setAxisVisible(QwtAxis::YRight, true);
    setAxisTitle(QwtAxis::YRight, small_text(right_title, 9));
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
        small_text(QString("%1%2 %3 limit").arg(sign > 0 ? "+" : "−").arg(limit).arg(unit), 8));
    m->setLabelAlignment(Qt::AlignLeft | (sign > 0 ? Qt::AlignTop : Qt::AlignBottom));
    m->setZ(15.0);  // above the grid (10), under the curves (20), which are drawn by frame
    m->attach(this);
  }
}

int StripChart::columns() const { return std::max(100, canvas()->width()); }

void StripChart::show_range(const SampleRing& ring, double t0, double t1) {
  page_.live = false;
  draw_whole(ring, t0, t1);
}

void StripChart::follow(const SampleRing& ring, double window) {
  if (page_continues(ring, window)) {
    draw_new_samples(ring);
    return;
  }
  page_ = {true, 0.0, std::max(ring.newest_time() + (1.0 - kHistoryKept) * window, window),
           columns()};
  page_.t0 = page_.t1 - window;
  draw_whole(ring, page_.t0, page_.t1);
}

bool StripChart::page_continues(const SampleRing& ring, double window) const {
  if (!page_.live || zoomed() || page_.columns != columns() || ring.size() == 0 ||
      ring.newest_time() > page_.t1 || std::abs((page_.t1 - page_.t0) - window) > 1e-9)
    return false;
  for (const Curve& c : curves_) {
    if (c.data.empty()) continue;
    // The last point drawn is still a sample of the ring (not cleared by a new core).
    const double last = c.data.t.back();
    const std::size_t i = ring.lower_bound(last);
    if (i == ring.size() || ring.time(i) != last) return false;
  }
  return true;
}

void StripChart::draw_whole(const SampleRing& ring, double t0, double t1) {
  const int n = columns();
  for (Curve& c : curves_) {
    c.data.t.reserve(4 * static_cast<std::size_t>(n) + 8);
    c.data.v.reserve(4 * static_cast<std::size_t>(n) + 8);
    decimate_min_max(ring, c.spec.channel, t0, t1, n, c.data);
    c.item->setRawSamples(c.data.t.data(), c.data.v.data(), static_cast<int>(c.data.t.size()));
  }
  if (!zoomed()) {
    setAxisScale(QwtAxis::XBottom, t0, t1);
    autoscale(QwtAxis::YLeft, true);
  }
  if (isAxisVisible(QwtAxis::YRight)) autoscale(QwtAxis::YRight, true);
  ++full_draws_;
  replot();
}

void StripChart::draw_new_samples(const SampleRing& ring) {
  std::vector<int> from(curves_.size());
  double t_from = page_.t1;
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    Curve& c = curves_[i];
    from[i] = std::max(0, static_cast<int>(c.data.t.size()) - 1);
    if (!c.data.empty()) t_from = std::min(t_from, c.data.t.back());
    append_min_max(ring, c.spec.channel, page_.t0, page_.t1, page_.columns, c.data);
    c.item->setRawSamples(c.data.t.data(), c.data.v.data(), static_cast<int>(c.data.t.size()));
  }
  bool grown = autoscale(QwtAxis::YLeft, false);
  if (isAxisVisible(QwtAxis::YRight)) grown = autoscale(QwtAxis::YRight, false) || grown;
  auto* plot_canvas = qobject_cast<QwtPlotCanvas*>(canvas());
  const QPixmap* store = plot_canvas ? plot_canvas->backingStore() : nullptr;
  if (grown || !store || store->isNull() ||
      store->size() != canvas()->size() * store->devicePixelRatio()) {
    ++full_draws_;
    replot();
    return;
  }
  // The columns from the oldest curve end to the newest sample, a pixel either side.
  const QwtScaleMap x = canvasMap(QwtAxis::XBottom);
  const int x0 = static_cast<int>(std::floor(x.transform(std::max(t_from, page_.t0)))) - 2;
  const int x1 = static_cast<int>(std::ceil(x.transform(ring.newest_time()))) + 2;
  const QRect stripe = QRect(x0, 0, x1 - x0 + 1, canvas()->height()) & canvas()->contentsRect();
  if (stripe.isEmpty()) return;
  QPainter painter(const_cast<QPixmap*>(store));
  painter.setClipRect(stripe);
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    const Curve& c = curves_[i];
    const int to = static_cast<int>(c.data.t.size()) - 1;
    if (to > from[i])
      c.item->drawSeries(&painter, x, canvasMap(c.item->yAxis()), canvas()->contentsRect(), from[i],
                         to);
  }
  painter.end();
  canvas()->update(stripe);
}

bool StripChart::autoscale(QwtAxisId axis, bool may_shrink) {
  const std::size_t side = axis == QwtAxis::YLeft ? 0 : 1;
  double peak = 0.0;
  for (const Curve& c : curves_)
    if (c.spec.axis == axis && !c.data.empty() && c.data.min <= c.data.max)
      peak = std::max({peak, std::abs(c.data.min), std::abs(c.data.max)});
  double want = nice_ceiling(std::max(min_half_span_[side], 1.1 * peak));
  if (axis == QwtAxis::YLeft && limit_ > 0.0 && want > 0.75 * limit_)
    want = std::max(want, 1.1 * limit_);  // near the limit: show it
  // Grow at once, shrink only when the data uses less than a third: a steady axis.
  double& current = half_span_[side];
  const bool changed = want > current || (may_shrink && want < current / 3.0);
  if (changed) current = want;
  if (changed || may_shrink) setAxisScale(axis, -current, current);
  return changed;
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
