#include "mechanism_view.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolButton>
#include <QToolTip>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <iterator>

#include "archi/model/kinematics.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "palette.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {

// What the view shows of the plane (m): a little beyond the strokes, rails at y = 0.
constexpr double kLeft = -0.12, kRight = 2.22, kBottom = -0.98, kTop = 0.16;
constexpr double kDriveWidth = 0.07, kDriveHeight = 0.04;  // drawn size of a carriage (m)

constexpr double kMaxZoom = 60.0;
const char* const kHelp =
    "Wheel: zoom; drag: pan; double-click: whole machine; click the program's path: its line "
    "in the program";
constexpr double kPickRadius_px = 8.0;

QColor rapid_color() { return QColor(90, 110, 150); }
QColor feed_color() { return QColor(20, 60, 160); }
QColor run_color() { return QColor(40, 160, 70); }
// The part run when the path is coloured by its limits (where green is the programmed feed's).
QColor run_over_limits_color() { return QColor(90, 90, 90); }
QColor pick_color() { return QColor(255, 140, 0); }

/// The points of a segment's x, y path: its two ends for a line, a point every 2° (at
/// least 8) for an arc.
void append_points(const Segment& s, std::vector<QPointF>& out) {
  out.emplace_back(s.start.x(), s.start.y());
  if (s.kind == SegmentKind::arc) {
    const Eigen::Vector2d a = s.start.head<2>() - s.center;
    const Eigen::Vector2d b = s.end.head<2>() - s.center;
    const double r = a.norm();
    const double a0 = std::atan2(a.y(), a.x());
    double sweep = std::atan2(b.y(), b.x()) - a0;
    if (s.direction > 0) {
      while (sweep <= 1e-12) sweep += 2.0 * kPi;
    } else {
      while (sweep >= -1e-12) sweep -= 2.0 * kPi;
    }
    const int n = std::max(8, static_cast<int>(std::ceil(std::abs(sweep) / radians(2.0))));
    for (int i = 1; i < n; ++i) {
      const double t = a0 + sweep * i / n;
      out.emplace_back(s.center.x() + r * std::cos(t), s.center.y() + r * std::sin(t));
    }
  }
  out.emplace_back(s.end.x(), s.end.y());
}

/// Runs of points bound by the same limit and on the same kind of line (G0 or not), so that a
/// run is drawn in one colour and one dash.
std::vector<LimitRun> limit_and_rapid_runs(const ProgramFeedLimits& l) {
  std::vector<LimitRun> runs;
  for (std::size_t i = 0; i + 1 < l.limits.size(); ++i) {
    if (runs.empty() || runs.back().limit != l.limits[i] ||
        l.rapid[runs.back().first] != l.rapid[i])
      runs.push_back({l.limits[i], i, i + 1});
    else
      runs.back().last = i + 1;
  }
  return runs;
}

/// Some point of `a` is half a pixel or more from where it is in `b`.
bool moved_half_a_pixel(const std::vector<QPointF>& a, const std::vector<QPointF>& b) {
  if (a.size() != b.size()) return true;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::max(std::abs(a[i].x() - b[i].x()), std::abs(a[i].y() - b[i].y())) >= 0.5) return true;
  return false;
}
double distance_to_segment(const QPointF& p, const QPointF& a, const QPointF& b) {
  const QPointF ab = b - a;
  const double len2 = QPointF::dotProduct(ab, ab);
  const double t = len2 > 0 ? std::clamp(QPointF::dotProduct(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  const QPointF d = p - (a + t * ab);
  return std::hypot(d.x(), d.y());
}

}  // namespace

MechanismView::MechanismView(const Machine& machine, const WorkspaceMargin& near, QWidget* parent)
    : QWidget(parent),
      machine_(machine),
      near_(near),
      workspace_(machine, QRectF(QPointF(kLeft, kBottom), QPointF(kRight, 0.0)), 0.006),
      measured_(kPaperMoveStart),
      desired_(kPaperMoveStart),
      q_(inverse_kinematics(machine.geometry, kPaperMoveStart).value_or(DrivePositions::Zero())) {
  setObjectName("mechanismView");
  setAttribute(Qt::WA_OpaquePaintEvent);  // the backdrop covers every pixel
  setBackgroundRole(QPalette::Base);
  center_ = Eigen::Vector2d((kLeft + kRight) / 2.0, (kBottom + kTop) / 2.0);
  reset_ = new QToolButton(this);
  reset_->setObjectName("resetView");
  reset_->setText("⌂ whole machine");
  reset_->setToolTip("Reset zoom and pan (or double-click the view)");
  reset_->setAutoRaise(false);
  reset_->hide();
  connect(reset_, &QToolButton::clicked, this, &MechanismView::reset_view);
  fit_ = new QToolButton(this);
  fit_->setObjectName("fitProgram");
  fit_->setText("Fit program");
  fit_->setToolTip("Zoom onto the loaded program's path");
  fit_->hide();
  connect(fit_, &QToolButton::clicked, this, &MechanismView::fit_program);
}

QString MechanismView::tooltip_at(const QPointF& at) const {
  const QTransform w = world_to_widget();
  for (const auto* near : {&plot_.near, &path_near_})
    for (const NearStretch& s : *near)
      for (const Pose& x : s.points)
        if (QLineF(w.map(QPointF(x.x(), x.y())), at).length() <= kPickRadius_px)
          return QString("Within the workspace margin: %1%2")
              .arg(s.what, s.line > 0 ? QString(" (nearest at line %1)").arg(s.line) : QString());
  return kHelp;
}

bool MechanismView::event(QEvent* event) {
  if (event->type() == QEvent::ToolTip) {
    const auto* help = static_cast<QHelpEvent*>(event);
    QToolTip::showText(help->globalPos(), tooltip_at(help->pos()), this);
    return true;
  }
  return QWidget::event(event);
}

QString MechanismView::near_text() const {
  const NearStretch* nearest_program = nearest(plot_.near);
  const NearStretch* nearest_path = nearest(path_near_);
  const NearStretch* n = nearest_program;
  if (!n || (nearest_path && nearest_path->used > n->used)) n = nearest_path;
  if (!n) return {};
  return QString("nearest: %1%2%3")
      .arg(
          n->what, n->line > 0 ? QString(" (line %1)").arg(n->line) : QString(),
          plot_.near_dropped > 0
              ? QString("; %1 stretches farther from their limit not drawn").arg(plot_.near_dropped)
              : QString());
}

void MechanismView::show_program(Backplot backplot) {
  plot_ = std::move(backplot);
  plot_.rapid.resize(plot_.segments.size(), false);
  points_.clear();
  first_point_.clear();
  first_point_.reserve(plot_.segments.size() + 1);
  for (const Segment& seg : plot_.segments) {
    first_point_.push_back(points_.size());
    append_points(seg, points_);
  }
  first_point_.push_back(points_.size());
  program_runs_ = limit_and_rapid_runs(plot_.limits);
  program_shares_ = length_limit_shares(plot_.limits);
  program_limit_text_ = plot_.limits.empty() ? QString() : describe_limit_shares(program_shares_);
  done_ = 0;
  last_line_ = -1;
  highlighted_line_ = 0;
  backplot_dirty_ = true;
  fit_->setVisible(!plot_.segments.empty());
  resizeEvent(nullptr);
  update();
}

void MechanismView::fit_program() {
  if (points_.empty()) return;
  double x0 = points_.front().x(), x1 = x0, y0 = points_.front().y(), y1 = y0;
  for (const QPointF& p : points_) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  const double w = std::max(x1 - x0, 0.01) * 1.3, h = std::max(y1 - y0, 0.01) * 1.3;
  zoom_ = std::clamp(std::min((kRight - kLeft) / w, (kTop - kBottom) / h), 1.0, kMaxZoom);
  center_ = Eigen::Vector2d((x0 + x1) / 2.0, (y0 + y1) / 2.0);
  view_changed();
}

void MechanismView::show_program_progress(int line, bool running) {
  if (plot_.segments.empty()) return;
  std::size_t done = done_;
  if (running && line > 0) {
    // Segments are in program order: those of earlier lines have run.
    const auto it = std::lower_bound(plot_.segments.begin(), plot_.segments.end(), line,
                                     [](const Segment& s, int l) { return s.source_line < l; });
    done = static_cast<std::size_t>(it - plot_.segments.begin());
    last_line_ = line;
  } else if (was_running_ && !running) {
    // Ended: all of it ran if the last line was reached, else it stopped where it was.
    if (last_line_ >= plot_.segments.back().source_line) done = plot_.segments.size();
  } else if (running && !was_running_) {
    done = 0;
  }
  if (running && !was_running_ && line <= 0) done = 0;
  was_running_ = running;
  if (done != done_) {
    done_ = done;
    update();
  }
}

void MechanismView::highlight_line(int line) {
  line = std::max(0, line);
  if (line == highlighted_line_) return;
  highlighted_line_ = line;
  update();
}

void MechanismView::reset_view() {
  zoom_ = 1.0;
  center_ = Eigen::Vector2d((kLeft + kRight) / 2.0, (kBottom + kTop) / 2.0);
  view_changed();
}

void MechanismView::view_changed() {
  backdrop_dirty_ = true;
  backplot_dirty_ = true;
  const bool moved =
      zoom_ != 1.0 ||
      (center_ - Eigen::Vector2d((kLeft + kRight) / 2.0, (kBottom + kTop) / 2.0)).norm() > 1e-9;
  reset_->setVisible(moved);
  update();
}

void MechanismView::resizeEvent(QResizeEvent*) {
  reset_->adjustSize();
  reset_->move(width() - reset_->width() - 6, height() - reset_->height() - 6);
  fit_->adjustSize();
  fit_->move(reset_->x() - fit_->width() - 4, height() - fit_->height() - 6);
  backplot_dirty_ = true;
}

QPointF MechanismView::to_widget(const Eigen::Vector2d& world) const {
  return world_to_widget().map(QPointF(world.x(), world.y()));
}

int MechanismView::line_at(const QPointF& widget_point) const {
  if (plot_.segments.empty()) return 0;
  const QTransform w = world_to_widget();
  const QPointF p = w.inverted().map(widget_point);
  const double tolerance = kPickRadius_px / w.m11();
  double best = tolerance;
  int line = 0;
  for (std::size_t k = 0; k < plot_.segments.size(); ++k) {
    for (std::size_t i = first_point_[k]; i + 1 < first_point_[k + 1]; ++i) {
      const QPointF& a = points_[i];
      const QPointF& b = points_[i + 1];
      // Cheap reject: the box of the piece grown by the tolerance.
      if (p.x() < std::min(a.x(), b.x()) - best || p.x() > std::max(a.x(), b.x()) + best ||
          p.y() < std::min(a.y(), b.y()) - best || p.y() > std::max(a.y(), b.y()) + best)
        continue;
      const double d = distance_to_segment(p, a, b);
      if (d < best) {
        best = d;
        line = plot_.segments[k].source_line;
      }
    }
  }
  return line;
}

void MechanismView::wheelEvent(QWheelEvent* event) {
  const double steps = event->angleDelta().y() / 120.0;
  if (steps == 0.0) return;
  const QTransform w = world_to_widget();
  const QPointF at = w.inverted().map(event->position());
  const double zoom = std::clamp(zoom_ * std::pow(1.25, steps), 1.0, kMaxZoom);
  // The world point under the cursor stays under it.
  const Eigen::Vector2d p(at.x(), at.y());
  center_ = p + (center_ - p) * (zoom_ / zoom);
  zoom_ = zoom;
  if (zoom_ == 1.0) center_ = Eigen::Vector2d((kLeft + kRight) / 2.0, (kBottom + kTop) / 2.0);
  view_changed();
  event->accept();
}

void MechanismView::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton) return QWidget::mousePressEvent(event);
  pressed_ = true;
  dragging_ = false;
  press_at_ = event->position().toPoint();
  press_center_ = center_;
}

void MechanismView::mouseMoveEvent(QMouseEvent* event) {
  if (!pressed_) return;
  const QPoint d = event->position().toPoint() - press_at_;
  if (!dragging_ && d.manhattanLength() < 4) return;
  dragging_ = true;
  setCursor(Qt::ClosedHandCursor);
  const double s = world_to_widget().m11();
  center_ = press_center_ - Eigen::Vector2d(d.x() / s, -d.y() / s);
  view_changed();
}

void MechanismView::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || !pressed_) return QWidget::mouseReleaseEvent(event);
  pressed_ = false;
  if (dragging_) {
    dragging_ = false;
    unsetCursor();
    return;
  }
  const int line = line_at(event->position());
  if (line > 0) {
    highlight_line(line);
    emit lineClicked(line);
  }
}

void MechanismView::mouseDoubleClickEvent(QMouseEvent*) { reset_view(); }

void MechanismView::show_state(const Pose& measured, const DrivePositions& q, const Pose& desired) {
  const bool was_live = live_;
  measured_ = measured;
  q_ = q;
  desired_ = desired;
  live_ = true;
  std::vector<QPointF> at = state_drawn_at();
  QString text = readout();
  // The workspace map follows θ (refresh_backdrop): a turn repaints the whole view.
  if (!was_live || moved_half_a_pixel(at, drawn_at_)) {
    drawn_at_ = std::move(at);
    drawn_readout_ = std::move(text);
    ++state_repaints_;
    update();
  } else if (text != drawn_readout_) {
    drawn_readout_ = std::move(text);
    ++readout_repaints_;
    update(readout_band());
  }
}

void MechanismView::show_no_state() {
  live_ = false;
  drawn_at_.clear();
  update();
}

std::vector<QPointF> MechanismView::state_drawn_at() const {
  const QTransform w = world_to_widget();
  std::vector<QPointF> at;
  at.reserve(16);
  auto add = [&](double x, double y) { at.push_back(w.map(QPointF(x, y))); };
  for (const Pose* x : {&measured_, &desired_}) {
    const ArmJoints b = arm_joints(machine_.geometry, *x);
    add(b.b12.x(), b.b12.y());
    add(b.b34.x(), b.b34.y());
    add(x->x(), x->y());
    add(x->x() - 0.05 * std::sin(x->z()), x->y() + 0.05 * std::cos(x->z()));  // the angle mark
  }
  for (int d = 0; d < kDrives; ++d) add(q_[d], 0.0);
  // Not pixels: whether the desired nacelle is drawn (only while the measured one lags it
  // visibly), and θ in degrees, which the workspace map follows.
  at.emplace_back((desired_ - measured_).head<2>().norm() > 0.002 ? 1.0 : 0.0,
                  degrees(measured_.z()));
  return at;
}

QString MechanismView::readout() const {
  return QString("x %1 mm   y %2 mm   θ %3°%4")
      .arg(fixed(measured_.x() * 1000.0, 1), fixed(measured_.y() * 1000.0, 1),
           fixed(degrees(measured_.z()), 1), live_ ? "" : "   (no live data)");
}

QRect MechanismView::readout_band() const { return QRect(8, 2, width() / 2, 20); }

void MechanismView::show_path(std::vector<Pose> path, std::vector<FeedLimit> limits) {
  if (path == path_ && limits == path_limits_) return;  // as drawn: nothing to redraw
  path_runs_ = limits.size() == path.size() ? limit_runs(limits) : std::vector<LimitRun>{};
  path_near_ = near_stretches(machine_, near_, path);
  path_ = std::move(path);
  path_limits_ = std::move(limits);
  backplot_dirty_ = true;
  update();
}

void MechanismView::show_target(std::optional<Pose> target, bool allowed) {
  if (target == target_ && allowed == target_allowed_) return;
  target_ = target;
  target_allowed_ = allowed;
  update();
}

QTransform MechanismView::world_to_widget() const {
  // A band at the top for the readout, margins for the scale labels.
  const double header = 22.0, margin = 26.0;
  const double sx = (width() - 2 * margin) / (kRight - kLeft);
  const double sy = (height() - header - 2 * margin) / (kTop - kBottom);
  const double s = std::min(sx, sy) * zoom_;  // same scale on both axes: true shapes
  // center_ is drawn at the middle of the area below the header; x right, y up.
  const double cx = width() / 2.0;
  const double cy = header + (height() - header) / 2.0;
  return QTransform(s, 0, 0, -s, cx - s * center_.x(), cy + s * center_.y());
}

void MechanismView::draw_nacelle(QPainter& p, const QTransform& w, const Pose& x,
                                 const QColor& color, bool solid) const {
  const ArmJoints b = arm_joints(machine_.geometry, x);
  const QPointF b12 = w.map(QPointF(b.b12.x(), b.b12.y()));
  const QPointF b34 = w.map(QPointF(b.b34.x(), b.b34.y()));
  const QPointF c = w.map(QPointF(x.x(), x.y()));
  p.setPen(QPen(color, solid ? 7 : 4, solid ? Qt::SolidLine : Qt::DashLine, Qt::RoundCap));
  p.drawLine(b12, b34);
  // A short mark along the nacelle's normal shows its angle at a glance.
  const Eigen::Vector2d n(-std::sin(x.z()), std::cos(x.z()));
  const QPointF tip = w.map(QPointF(x.x() + 0.05 * n.x(), x.y() + 0.05 * n.y()));
  p.setPen(QPen(color, 2));
  p.drawLine(c, tip);
  p.setBrush(solid ? QBrush(Qt::white) : Qt::NoBrush);
  p.drawEllipse(c, 4, 4);
}

bool MechanismView::refresh_backdrop(const QTransform& w) {
  // The map at most every 1.2 s while θ sweeps: every 0.4 s it took ~10 % of the console's
  // CPU following moves (perf), for a shaded area that moves little in 0.4 s.
  constexpr qint64 kMinInterval_ms = 1200;
  bool changed = backdrop_.size() != size() || backdrop_dirty_;
  backdrop_dirty_ = false;
  if (!workspace_.valid() || !workspace_clock_.isValid() ||
      workspace_clock_.elapsed() >= kMinInterval_ms) {
    if (workspace_.update(measured_.z(), radians(0.5))) {
      workspace_clock_.start();
      changed = true;
    }
  }
  if (!changed) return false;

  // Opaque (and so is composed_, a copy of it): each frame copies it rather than blends it.
  backdrop_ = QImage(size(), QImage::Format_RGB32);
  backdrop_.fill(palette().color(QPalette::Base));
  QPainter p(&backdrop_);
  p.setRenderHint(QPainter::Antialiasing);
  const Limits& lim = machine_.limits;
  QFont small = font();
  small.setPointSize(8);
  p.setFont(small);

  // Grid every 0.1 m, labelled every 0.5 m.
  p.setPen(QPen(QColor(0, 0, 0, 22), 1));
  for (int i = static_cast<int>(std::ceil(kLeft * 10)); i <= static_cast<int>(kRight * 10); ++i)
    p.drawLine(w.map(QPointF(i / 10.0, kBottom)), w.map(QPointF(i / 10.0, kTop)));
  for (int j = static_cast<int>(std::ceil(kBottom * 10)); j <= static_cast<int>(kTop * 10); ++j)
    p.drawLine(w.map(QPointF(kLeft, j / 10.0)), w.map(QPointF(kRight, j / 10.0)));
  p.setPen(QColor(120, 120, 120));
  for (int i = 0; i <= 4; ++i) {
    const QPointF a = w.map(QPointF(i * 0.5, kBottom));
    p.drawText(QRectF(a.x() - 30, a.y() + 2, 60, 14), Qt::AlignCenter,
               QString("x %1 m").arg(i * 0.5));
  }
  for (double y : {-0.5, -0.9}) {
    const QPointF a = w.map(QPointF(kLeft, y));
    p.drawText(QRectF(a.x() - 28, a.y() - 7, 26, 14), Qt::AlignRight | Qt::AlignVCenter,
               QString("%1").arg(y));
  }

  // Where the nacelle's centre may be at the current angle.
  {
    p.save();
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    const QRectF r = workspace_.region();
    p.drawImage(w.mapRect(QRectF(r.left(), r.top(), r.width(), r.height())), workspace_.image());
    p.restore();
  }

  // Rails and strokes: sub-robot A's drives (1, 2) run in one plane, B's (3, 4) in another.
  const double rail_y[2] = {0.055, 0.095};
  p.setPen(QPen(QColor(90, 90, 90), 2));
  p.drawLine(w.map(QPointF(kLeft + 0.02, 0.0)), w.map(QPointF(kRight - 0.02, 0.0)));
  for (int s = 0; s < 2; ++s) {
    const QColor color = sub_robot_color(s);
    for (int d = 2 * s; d < 2 * s + 2; ++d) {
      const QPointF a = w.map(QPointF(lim.stroke[d].min, rail_y[s]));
      const QPointF b = w.map(QPointF(lim.stroke[d].max, rail_y[s]));
      p.setPen(QPen(color, 3, Qt::SolidLine, Qt::FlatCap));
      p.drawLine(a, b);
      p.drawLine(a + QPointF(0, -4), a + QPointF(0, 4));
      p.drawLine(b + QPointF(0, -4), b + QPointF(0, 4));
    }
    const QPointF label = w.map(QPointF(lim.stroke[2 * s].max, rail_y[s]));
    const QPointF label_end = w.map(QPointF(lim.stroke[2 * s + 1].min, rail_y[s]));
    p.setPen(color);
    p.drawText(QRectF(label.x(), label.y() - 8, label_end.x() - label.x(), 16), Qt::AlignCenter,
               s == 0 ? "A: 1, 2" : "B: 3, 4");
  }
  p.setPen(QColor(30, 120, 50));
  QFont legend = font();
  legend.setPointSize(9);
  p.setFont(legend);
  p.drawText(QRectF(8, 2, width() - 16, 20), Qt::AlignRight | Qt::AlignVCenter,
             QString("green: where the centre may go at θ = %1°")
                 .arg(fixed(degrees(workspace_.theta()), 0)));
  return true;
}

bool MechanismView::refresh_backplot(const QTransform& w) {
  constexpr qint64 kMinInterval_ms = 250;
  if (plot_.segments.empty() && path_.size() < 2) {
    const bool had = !backplot_image_.isNull();
    backplot_image_ = QImage();
    return had;
  }
  const bool progressed =
      done_ != backplot_done_ &&
      (!backplot_clock_.isValid() || backplot_clock_.elapsed() >= kMinInterval_ms ||
       done_ == plot_.segments.size() || done_ == 0);
  const bool same_layer = !backplot_dirty_ && backplot_image_.size() == size();
  if (same_layer && !progressed) return false;
  const bool by_limit = !program_runs_.empty();
  const auto rapid_at = [&](std::size_t k) {
    return plot_.rapid.begin() + static_cast<std::ptrdiff_t>(k);
  };
  if (same_layer && done_ > backplot_done_ &&
      std::find(rapid_at(backplot_done_), rapid_at(done_), true) == rapid_at(done_)) {
    // Only more feed moves have run: they are stroked over the layer in the colour of the
    // part run, which covers them as drawing the whole layer again would, at a cost that
    // grows with what ran since, not with the program (drawn whole, a program of 10⁵
    // segments is stroked 4 times a second). A rapid run draws the whole layer: its dashes
    // would not cover.
    QPainter p(&backplot_image_);
    p.setRenderHint(QPainter::Antialiasing, points_.size() < 200000);
    stroke_segments(p, w, backplot_done_, done_, /*rapid=*/false, /*run=*/true, by_limit);
    backplot_done_ = done_;
    backplot_clock_.start();
    return true;
  }
  ++backplot_draws_;
  backplot_dirty_ = false;
  backplot_done_ = done_;
  backplot_clock_.start();
  backplot_image_ = QImage(size(), QImage::Format_ARGB32_Premultiplied);
  backplot_image_.fill(Qt::transparent);
  QPainter p(&backplot_image_);
  // A long program is many short pieces: antialiasing only while it is cheap.
  p.setRenderHint(QPainter::Antialiasing, points_.size() < 200000);
  p.setBrush(Qt::NoBrush);
  // Four strokes: rapid and feed, not yet run and run. At the time-optimal feed the limits'
  // colours stand for the first two, the run part over them.
  draw_near(p, w, plot_.near);  // under the path: its own colour stays visible over the band
  if (path_.size() > 1) draw_near(p, w, path_near_);
  if (by_limit) draw_program_limits(p, w);
  for (int pass = by_limit ? 2 : 0; pass < 4; ++pass) {
    const bool run = pass >= 2;
    stroke_segments(p, w, run ? 0 : done_, run ? done_ : plot_.segments.size(), pass % 2 == 0, run,
                    by_limit);
  }
  // The planned move's path: dashed, which is slow to stroke, so drawn here and not per frame.
  if (path_.size() > 1) draw_planned_path(p, w);
  const QString near = near_text();
  if (!near.isEmpty()) {
    const int rows = (path_runs_.empty() ? 0 : 1) + (program_runs_.empty() ? 0 : 1);
    draw_limit_legend(p, QPointF(34, height() - 44 - 18 * rows),
                      "within the workspace margin:", {{near_limit_color(), near}});
  }
  if (plot_.refused_line > 0) {
    draw_line_path(p, w, plot_.refused_line, QPen(limit_color(), 3.0));
    const QPointF c = w.map(QPointF(plot_.refused_pose.x(), plot_.refused_pose.y()));
    p.setPen(QPen(limit_color(), 2.5));
    p.drawLine(c + QPointF(-7, -7), c + QPointF(7, 7));
    p.drawLine(c + QPointF(-7, 7), c + QPointF(7, -7));
  }
  return true;
}

void MechanismView::stroke_segments(QPainter& p, const QTransform& w, std::size_t from,
                                    std::size_t to, bool rapid, bool run, bool by_limit) const {
  // Points closer than half a pixel to the last one kept are dropped (a long program at the
  // whole machine's scale).
  QPainterPath path;
  QPointF last(-1e9, -1e9);
  for (std::size_t k = from; k < to; ++k) {
    if (plot_.rapid[k] != rapid) continue;
    const QPointF a = w.map(points_[first_point_[k]]);
    if ((a - last).manhattanLength() > 0.5) path.moveTo(a);
    last = a;
    for (std::size_t i = first_point_[k] + 1; i < first_point_[k + 1]; ++i) {
      const QPointF b = w.map(points_[i]);
      if ((b - last).manhattanLength() < 0.5 && i + 1 < first_point_[k + 1]) continue;
      path.lineTo(b);
      last = b;
    }
  }
  QPen pen(run     ? (by_limit ? run_over_limits_color() : run_color())
           : rapid ? rapid_color()
                   : feed_color(),
           (rapid ? 1.2 : 2.0) + (by_limit ? 1.0 : 0.0), rapid ? Qt::DashLine : Qt::SolidLine,
           Qt::RoundCap, Qt::RoundJoin);
  p.setPen(pen);
  p.setBrush(Qt::NoBrush);
  p.drawPath(path);
}

void MechanismView::draw_near(QPainter& p, const QTransform& w,
                              const std::vector<NearStretch>& near) const {
  p.setPen(QPen(near_limit_color(), 11.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
  for (const NearStretch& s : near) {
    // A stretch is sampled every millimetre: points closer than half a pixel to the last one
    // kept are dropped, or a long one (a program of many turns) takes the event loop for long.
    QPainterPath path;
    QPointF last = w.map(QPointF(s.points.front().x(), s.points.front().y()));
    path.moveTo(last);
    for (std::size_t i = 1; i < s.points.size(); ++i) {
      const QPointF b = w.map(QPointF(s.points[i].x(), s.points[i].y()));
      if ((b - last).manhattanLength() < 0.5 && i + 1 < s.points.size()) continue;
      path.lineTo(b);
      last = b;
    }
    if (s.points.size() == 1) path.lineTo(path.currentPosition());  // a dot, of the band's width
    p.drawPath(path);
  }
}

void MechanismView::draw_planned_path(QPainter& p, const QTransform& w) const {
  p.setRenderHint(QPainter::Antialiasing);
  auto polyline = [&](std::size_t first, std::size_t last) {
    QPainterPath path;
    path.moveTo(w.map(QPointF(path_[first].x(), path_[first].y())));
    for (std::size_t i = first + 1; i <= last; ++i)
      path.lineTo(w.map(QPointF(path_[i].x(), path_[i].y())));
    return path;
  };
  if (path_runs_.empty()) {
    p.setPen(QPen(QColor(20, 60, 160), 2, Qt::DashLine));
    p.drawPath(polyline(0, path_.size() - 1));
    return;
  }
  // A white halo under the runs sets the path apart from the arms it crosses.
  p.setPen(QPen(QColor(255, 255, 255, 220), 7.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
  p.drawPath(polyline(0, path_.size() - 1));
  for (const LimitRun& run : path_runs_) {
    p.setPen(QPen(feed_limit_color(run.limit), 4.0, Qt::SolidLine, Qt::FlatCap, Qt::RoundJoin));
    p.drawPath(polyline(run.first, run.last));
  }
  // The legend, bottom left (above the scale labels): what each colour means.
  std::vector<std::pair<QColor, QString>> entries;
  for (const FeedLimit l :
       {FeedLimit::drive_force, FeedLimit::drive_speed, FeedLimit::feed_change, FeedLimit::none})
    entries.emplace_back(feed_limit_color(l), feed_limit_name(l));
  draw_limit_legend(p, QPointF(34, height() - 44), "fastest move, feed bound by:", entries);
}

void MechanismView::draw_program_limits(QPainter& p, const QTransform& w) const {
  const ProgramFeedLimits& l = plot_.limits;
  for (const LimitRun& run : program_runs_) {
    QPainterPath path;
    QPointF last = w.map(QPointF(l.path[run.first].x(), l.path[run.first].y()));
    path.moveTo(last);
    for (std::size_t i = run.first + 1; i <= run.last; ++i) {
      const QPointF b = w.map(QPointF(l.path[i].x(), l.path[i].y()));
      if ((b - last).manhattanLength() < 0.5 && i < run.last) continue;
      path.lineTo(b);
      last = b;
    }
    const bool rapid = l.rapid[run.first];
    p.setPen(QPen(feed_limit_color(run.limit), rapid ? 1.5 : 2.5,
                  rapid ? Qt::DashLine : Qt::SolidLine, Qt::FlatCap, Qt::RoundJoin));
    p.drawPath(path);
  }
  // The legend with each limit's share of the path, largest first; a row above the fastest
  // move's when both are shown.
  std::vector<FeedLimit> order;
  for (std::size_t i = 0; i < kFeedLimits; ++i)
    if (program_shares_[i] >= 0.005) order.push_back(static_cast<FeedLimit>(i));
  std::stable_sort(order.begin(), order.end(), [&](FeedLimit a, FeedLimit b) {
    return program_shares_[static_cast<std::size_t>(a)] >
           program_shares_[static_cast<std::size_t>(b)];
  });
  std::vector<std::pair<QColor, QString>> entries;
  for (const FeedLimit f : order)
    entries.emplace_back(
        feed_limit_color(f),
        QString("%1 %2 %")
            .arg(feed_limit_name(f))
            .arg(std::lround(100.0 * program_shares_[static_cast<std::size_t>(f)])));
  if (done_ > 0) entries.emplace_back(run_over_limits_color(), "run");
  draw_limit_legend(p, QPointF(34, height() - (path_runs_.empty() ? 44 : 62)),
                    "program at the time-optimal feed, bound by:", entries);
}

void MechanismView::draw_limit_legend(
    QPainter& p, QPointF at, const QString& title,
    const std::vector<std::pair<QColor, QString>>& entries) const {
  QFont legend = font();
  legend.setPointSize(9);
  p.setFont(legend);
  const QFontMetrics metrics(legend);
  // A light band under the words: the path and the arms may pass behind them.
  double width = metrics.horizontalAdvance(title) + 10;
  for (const auto& e : entries) width += 22 + metrics.horizontalAdvance(e.second) + 14;
  p.fillRect(QRectF(at.x() - 4, at.y() - metrics.ascent(), width, metrics.height() + 2),
             QColor(255, 255, 255, 200));
  p.setPen(QColor(30, 30, 30));
  p.drawText(at + QPointF(0, 4), title);
  at.rx() += metrics.horizontalAdvance(title) + 10;
  for (const auto& [color, name] : entries) {
    p.setPen(QPen(color, 4, Qt::SolidLine, Qt::FlatCap));
    p.drawLine(at, at + QPointF(18, 0));
    at.rx() += 22;
    p.setPen(QColor(30, 30, 30));
    p.drawText(at + QPointF(0, 4), name);
    at.rx() += metrics.horizontalAdvance(name) + 14;
  }
}

void MechanismView::draw_line_path(QPainter& p, const QTransform& w, int line,
                                   const QPen& pen) const {
  const auto by_line = [](const Segment& s, int l) { return s.source_line < l; };
  auto first = std::lower_bound(plot_.segments.begin(), plot_.segments.end(), line, by_line);
  // Joined pieces: a line inside one is drawn as that piece.
  if (plot_.tolerance_m > 0.0 && first != plot_.segments.begin() &&
      (first == plot_.segments.end() || first->source_line != line)) {
    line = std::prev(first)->source_line;
    first = std::lower_bound(plot_.segments.begin(), first, line, by_line);
  }
  QPainterPath path;
  for (auto it = first; it != plot_.segments.end() && it->source_line == line; ++it) {
    const auto k = static_cast<std::size_t>(it - plot_.segments.begin());
    path.moveTo(w.map(points_[first_point_[k]]));
    for (std::size_t i = first_point_[k] + 1; i < first_point_[k + 1]; ++i)
      path.lineTo(w.map(points_[i]));
  }
  p.setPen(pen);
  p.setBrush(Qt::NoBrush);
  p.drawPath(path);
}

void MechanismView::paintEvent(QPaintEvent* event) {
  const QTransform w = world_to_widget();
  const bool backdrop = refresh_backdrop(w);  // grid, workspace, rails: when they change
  const bool backplot = refresh_backplot(w);  // the program's path: likewise
  if (backdrop || backplot || composed_.size() != size()) {
    composed_ = backdrop_.copy();
    if (!backplot_image_.isNull()) QPainter(&composed_).drawImage(0, 0, backplot_image_);
  }
  QPainter p(this);
  p.drawImage(event->rect(), composed_, event->rect());
  p.setRenderHint(QPainter::Antialiasing);
  QFont small = font();
  small.setPointSize(8);
  p.setFont(small);
  if (highlighted_line_ > 0 && !plot_.segments.empty())
    draw_line_path(p, w, highlighted_line_,
                   QPen(pick_color(), 5.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));

  // The target (the planned path is in the backplot layer).
  if (target_)
    draw_nacelle(p, w, *target_, target_allowed_ ? QColor(30, 140, 60) : limit_color(), false);

  // Desired pose, when the measured one lags it visibly.
  const QColor ink = live_ ? QColor(30, 30, 30) : QColor(160, 160, 160);
  if (live_ && (desired_ - measured_).head<2>().norm() > 0.002)
    draw_nacelle(p, w, desired_, QColor(120, 120, 120), false);

  // Arms, drives, nacelle.
  const ArmJoints b = arm_joints(machine_.geometry, measured_);
  for (int d = 0; d < 4; ++d) {
    const Eigen::Vector2d joint = b.of_drive(d);
    const QColor color = live_ ? drive_color(d) : QColor(170, 170, 170);
    p.setPen(QPen(color, 3, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(w.map(QPointF(q_[d], 0.0)), w.map(QPointF(joint.x(), joint.y())));
  }
  for (int d = 0; d < 4; ++d) {
    const QColor color = live_ ? drive_color(d) : QColor(170, 170, 170);
    const QRectF block =
        w.mapRect(QRectF(q_[d] - kDriveWidth / 2, -kDriveHeight / 2, kDriveWidth, kDriveHeight));
    QColor fill = color;
    fill.setAlpha(170);
    p.setPen(QPen(color.darker(150), 1));
    p.setBrush(fill);
    p.drawRoundedRect(block, 2, 2);
    p.setPen(Qt::white);
    QFont bold = small;
    bold.setBold(true);
    p.setFont(bold);
    p.drawText(block, Qt::AlignCenter, QString::number(d + 1));
    p.setFont(small);
  }
  draw_nacelle(p, w, measured_, ink, true);

  // Readout and legend in the top band.
  p.setPen(QColor(30, 30, 30));
  QFont text = font();
  text.setPointSize(10);
  p.setFont(text);
  p.drawText(readout_band(), Qt::AlignLeft | Qt::AlignVCenter, readout());
}

}  // namespace archi::console
