#include "program_feed_plot.hpp"

#include <qwt_legend.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_scale_map.h>
#include <qwt_text.h>

#include <QPainter>
#include <algorithm>

#include "palette.hpp"
#include "plot_text.hpp"

namespace archi::console {
namespace {

QVector<QPointF> points_of(const FeedCurve& curve) {
  QVector<QPointF> points;
  points.reserve(static_cast<qsizetype>(curve.size()));
  for (std::size_t i = 0; i < curve.size(); ++i)
    points.append(QPointF(curve.path_mm[i], curve.feed_mm_min[i]));
  return points;
}

/// The stretches of `limits` against the path length, scaled to `length_mm` (the feed's: its
/// segments' lengths; the grid points' chords differ from them by far less than a pixel).
std::vector<ProgramFeedPlot::LimitStretch> stretches(const ProgramFeedLimits& limits,
                                                     double length_mm) {
  std::vector<ProgramFeedPlot::LimitStretch> out;
  std::vector<double> at{0.0};
  for (std::size_t i = 0; i + 1 < limits.path.size(); ++i)
    at.push_back(at.back() + 1000.0 * (limits.path[i + 1] - limits.path[i]).head<2>().norm());
  if (!(at.back() > 0.0)) return out;
  const double scale = length_mm / at.back();
  for (std::size_t i = 0; i + 1 < limits.path.size(); ++i) {
    if (!(at[i + 1] > at[i])) continue;  // a turn on the spot, a join: no length
    if (!out.empty() && out.back().limit == limits.limits[i])
      out.back().to_mm = scale * at[i + 1];
    else
      out.push_back({scale * at[i], scale * at[i + 1], limits.limits[i]});
  }
  return out;
}

/// The strip along the canvas's bottom, one colour per stretch.
class LimitStrip : public QwtPlotItem {
 public:
  explicit LimitStrip(const std::vector<ProgramFeedPlot::LimitStretch>& strip) : strip_(strip) {
    setZ(30.0);  // over the curves: the curves start at 0, under it
  }
  void draw(QPainter* painter, const QwtScaleMap& x, const QwtScaleMap&,
            const QRectF& canvas) const override {
    constexpr double kHeight = 5.0;
    for (const auto& s : strip_) {
      const double a = x.transform(s.from_mm), b = x.transform(s.to_mm);
      painter->fillRect(QRectF(a, canvas.bottom() - kHeight, std::max(1.0, b - a), kHeight),
                        feed_limit_color(s.limit));
    }
  }

 private:
  const std::vector<ProgramFeedPlot::LimitStretch>& strip_;
};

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
  (new LimitStrip(strip_))->attach(this);
  auto* legend = new QwtLegend();
  QFont legend_font = font();
  legend_font.setPointSize(8);
  legend->setFont(legend_font);
  insertLegend(legend, QwtPlot::TopLegend);
  setToolTip(
      "The feed along the program's path: what each line programs (F; G0 the rapid speed) "
      "and what the machine is planned to run. Below F: corners, exact stops, drive limits. "
      "At the time-optimal feed the strip along the bottom says what bounds the feed there, in "
      "the backplot's colours.");
  show_feed({}, false);
}

void ProgramFeedPlot::show_feed(const FeedAlongPath& feed, bool time_optimal,
                                const ProgramFeedLimits& limits) {
  strip_ = feed.empty() ? std::vector<LimitStretch>{} : stretches(limits, feed.length_mm);
  programmed_->setSamples(points_of(feed.programmed));
  // A move programs no feed: no grey steps and no legend entry for them.
  programmed_->setItemAttribute(QwtPlotItem::Legend, feed.empty() || feed.programmed.size() > 0);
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
