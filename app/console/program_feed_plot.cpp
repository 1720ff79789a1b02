#include "program_feed_plot.hpp"

#include <qwt_legend.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_text.h>

#include <algorithm>

namespace archi::console {
namespace {

QwtText small_text(const QString& text, int point_size) {
  QwtText t(text);
  QFont f = t.font();
  f.setPointSize(point_size);
  t.setFont(f);
  return t;
}

QVector<QPointF> points_of(const FeedCurve& curve) {
  QVector<QPointF> points;
  points.reserve(static_cast<qsizetype>(curve.size()));
  for (std::size_t i = 0; i < curve.size(); ++i)
    points.append(QPointF(curve.path_mm[i], curve.feed_mm_min[i]));
  return points;
}

}  // namespace

ProgramFeedPlot::ProgramFeedPlot(QWidget* parent) : QwtPlot(parent) {
  setObjectName("feedAlongPath");
  auto* canvas = new QwtPlotCanvas();
  canvas->setFrameStyle(QFrame::Box | QFrame::Plain);
  canvas->setLineWidth(1);
  setCanvas(canvas);
  setCanvasBackground(Qt::white);  // after setCanvas(): it is the canvas's
  setAxisTitle(QwtAxis::XBottom, small_text("path length (mm)", 8));
  setAxisTitle(QwtAxis::YLeft, small_text("feed (mm/min)", 8));
  QFont axis_font = font();
  axis_font.setPointSize(7);
  for (QwtAxisId a : {QwtAxis::XBottom, QwtAxis::YLeft}) setAxisFont(a, axis_font);
  auto* grid = new QwtPlotGrid();
  grid->setMajorPen(QColor(0, 0, 0, 22), 0.0, Qt::SolidLine);
  grid->attach(this);

  programmed_ = new QwtPlotCurve("programmed F");
  // Wide and light under the planned feed: where the machine runs at F, both are seen.
  programmed_->setPen(QColor(170, 170, 170), 4.0);
  planned_ = new QwtPlotCurve("planned feed");
  planned_->setPen(QColor(20, 60, 160), 1.2);
  for (QwtPlotCurve* c : {programmed_, planned_}) {
    c->setPaintAttribute(QwtPlotCurve::FilterPoints, false);  // reduced per column already
    c->setRenderHint(QwtPlotItem::RenderAntialiased, true);
    c->attach(this);
  }
  auto* legend = new QwtLegend();
  QFont legend_font = font();
  legend_font.setPointSize(8);
  legend->setFont(legend_font);
  insertLegend(legend, QwtPlot::TopLegend);
  setToolTip(
      "The feed along the program's path: what each line programs (F; G0 the rapid speed) "
      "and what the machine is planned to run. Below F: corners, exact stops, drive limits.");
  show_feed({}, false);
}

void ProgramFeedPlot::show_feed(const FeedAlongPath& feed, bool time_optimal) {
  programmed_->setSamples(points_of(feed.programmed));
  planned_->setSamples(points_of(feed.planned));
  planned_->setTitle(time_optimal ? "planned feed (time-optimal)" : "planned feed");
  const double top =
      std::max({1.0,
                feed.programmed.size() ? *std::max_element(feed.programmed.feed_mm_min.begin(),
                                                           feed.programmed.feed_mm_min.end())
                                       : 0.0,
                feed.planned.size() ? *std::max_element(feed.planned.feed_mm_min.begin(),
                                                        feed.planned.feed_mm_min.end())
                                    : 0.0});
  setAxisScale(QwtAxis::YLeft, 0.0, 1.05 * top);
  setAxisScale(QwtAxis::XBottom, 0.0, std::max(1.0, feed.length_mm));
  replot();
}

}  // namespace archi::console
