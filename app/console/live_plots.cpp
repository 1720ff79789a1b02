#include "live_plots.hpp"

#include <qwt_interval.h>

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>

#include "palette.hpp"
#include "strip_chart.hpp"

namespace archi::console {

LivePlots::LivePlots(double force_limit_N, double period_s, QWidget* parent)
    : QWidget(parent),
      history_(static_cast<std::size_t>(std::ceil((kMaxWindow_s + 2.0) / period_s))) {
  auto* controls = controls_ = new QHBoxLayout();
  controls->addWidget(new QLabel("Time window"));
  window_ = new QDoubleSpinBox();
  window_->setRange(kMinWindow_s, kMaxWindow_s);
  window_->setDecimals(0);
  window_->setSingleStep(1.0);
  window_->setValue(10.0);
  window_->setSuffix(" s");
  controls->addWidget(window_);
  pause_ = new QPushButton("Pause");
  pause_->setCheckable(true);
  pause_->setToolTip("Hold the plots still; drag a rectangle to zoom, right-click to zoom out");
  controls->addWidget(pause_);
  controls->addStretch(1);

  forces_ = new StripChart("Drive forces", "force (N)", "",
                           {{Channel::force1, "F1", drive_color(0)},
                            {Channel::force2, "F2", drive_color(1)},
                            {Channel::force3, "F3", drive_color(2)},
                            {Channel::force4, "F4", drive_color(3)}},
                           50.0, 0.0);
  forces_->add_limit_lines(force_limit_N, "N");
  errors_ = new StripChart("Tracking errors x_d − x", "x, y (mm)", "θ (°)",
                           {{Channel::error_x_mm, "x (mm)", axis_color(0)},
                            {Channel::error_y_mm, "y (mm)", axis_color(1)},
                            {Channel::error_theta_deg, "θ (°)", axis_color(2), QwtAxis::YRight}},
                           0.1, 0.05);
  internal_ = new StripChart("Internal force λ", "force (N)", "",
                             {{Channel::internal_N, "λ", QColor(60, 60, 60)}}, 10.0, 0.0);

  auto* lower = new QSplitter(Qt::Horizontal);
  lower->addWidget(errors_);
  lower->addWidget(internal_);
  lower->setStretchFactor(0, 3);
  lower->setStretchFactor(1, 2);
  lower->setChildrenCollapsible(false);
  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(forces_);
  split->addWidget(lower);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  split->setChildrenCollapsible(false);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addLayout(controls);
  layout->addWidget(split, 1);

  timer_ = new QTimer(this);
  timer_->setInterval(30);
  connect(timer_, &QTimer::timeout, this, [this] {
    if (dirty_ && !paused_) redraw();
  });  // started while shown: no wake-ups behind the comparison tab
  connect(window_, &QDoubleSpinBox::valueChanged, this, [this] {
    dirty_ = true;
    redraw();
  });
  connect(pause_, &QPushButton::toggled, this, &LivePlots::apply_pause);
  for (StripChart* c : {forces_, errors_, internal_})
    connect(c, &StripChart::zoomChanged, this, [this, c] { redraw_chart(c); });
}

LivePlots::~LivePlots() = default;

void LivePlots::showEvent(QShowEvent* event) {
  timer_->start();
  QWidget::showEvent(event);
}

void LivePlots::hideEvent(QHideEvent* event) {
  timer_->stop();
  QWidget::hideEvent(event);
}

void LivePlots::append(const PlotSample& s) {
  history_.append(s);
  dirty_ = true;
}

void LivePlots::set_window(double seconds) { window_->setValue(seconds); }
double LivePlots::window() const { return window_->value(); }

void LivePlots::set_paused(bool paused) { pause_->setChecked(paused); }

void LivePlots::apply_pause(bool paused) {
  paused_ = paused;
  pause_->setText(paused ? "Resume" : "Pause");
  if (paused) {
    held_ = std::make_unique<SampleRing>(history_);
    redraw();
  } else {
    held_.reset();
  }
  for (StripChart* c : {forces_, errors_, internal_}) c->set_zoom_enabled(paused);
  if (!paused) redraw();
}

void LivePlots::add_control(QWidget* w) { controls_->insertWidget(controls_->count() - 1, w); }

void LivePlots::redraw() {
  dirty_ = false;
  ++redraws_;
  for (StripChart* c : {forces_, errors_, internal_}) redraw_chart(c);
}

void LivePlots::redraw_chart(StripChart* chart) {
  const SampleRing& ring = held_ ? *held_ : history_;
  if (chart->zoomed()) {
    const QwtInterval x = chart->axisInterval(QwtAxis::XBottom);
    chart->show_range(ring, x.minValue(), x.maxValue());
  } else if (held_) {
    const double t1 = std::max(ring.newest_time(), window());
    chart->show_range(ring, t1 - window(), t1);
  } else {
    chart->follow(ring, window());
  }
}

std::pair<double, double> LivePlots::shown_time() const {
  const QwtInterval x = forces_->axisInterval(QwtAxis::XBottom);
  return {x.minValue(), x.maxValue()};
}

std::size_t LivePlots::points_drawn() const {
  return forces_->points_drawn() + errors_->points_drawn() + internal_->points_drawn();
}

}  // namespace archi::console
