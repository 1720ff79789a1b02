#include "mechanism_view.hpp"

#include <QPainter>
#include <QPainterPath>
#include <cmath>

#include "archi/model/kinematics.hpp"
#include "palette.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {

// What the view shows of the plane (m): a little beyond the strokes, rails at y = 0.
constexpr double kLeft = -0.12, kRight = 2.22, kBottom = -0.98, kTop = 0.16;
constexpr double kDriveWidth = 0.07, kDriveHeight = 0.04;  // drawn size of a carriage (m)

Pose paper_start() { return Pose(0.95, -0.5, kPi / 2.0); }

}  // namespace

MechanismView::MechanismView(const Machine& machine, QWidget* parent)
    : QWidget(parent),
      machine_(machine),
      workspace_(machine, QRectF(QPointF(kLeft, kBottom), QPointF(kRight, 0.0)), 0.006),
      measured_(paper_start()),
      desired_(paper_start()),
      q_(inverse_kinematics(machine.geometry, paper_start()).value_or(DrivePositions::Zero())) {
  setAttribute(Qt::WA_OpaquePaintEvent);  // the backdrop covers every pixel
  setBackgroundRole(QPalette::Base);
}

void MechanismView::show_state(const Pose& measured, const DrivePositions& q, const Pose& desired) {
  measured_ = measured;
  q_ = q;
  desired_ = desired;
  live_ = true;
  update();
}

void MechanismView::show_no_state() {
  live_ = false;
  update();
}

void MechanismView::show_path(std::vector<Pose> path) {
  path_ = std::move(path);
  update();
}

void MechanismView::show_target(std::optional<Pose> target, bool allowed) {
  target_ = target;
  target_allowed_ = allowed;
  update();
}

QTransform MechanismView::world_to_widget() const {
  // A band at the top for the readout, margins for the scale labels.
  const double header = 22.0, margin = 26.0;
  const double sx = (width() - 2 * margin) / (kRight - kLeft);
  const double sy = (height() - header - 2 * margin) / (kTop - kBottom);
  const double s = std::min(sx, sy);  // same scale on both axes: true shapes
  const double ox = (width() - s * (kRight - kLeft)) / 2.0;
  const double oy = header + (height() - header - s * (kTop - kBottom)) / 2.0;
  // x right, y up: widget y grows downwards.
  return QTransform(s, 0, 0, -s, ox - s * kLeft, oy + s * kTop);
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

void MechanismView::refresh_backdrop(const QTransform& w) {
  constexpr qint64 kMinInterval_ms = 400;
  bool changed = backdrop_.size() != size();
  if (!workspace_.valid() || !workspace_clock_.isValid() ||
      workspace_clock_.elapsed() >= kMinInterval_ms) {
    if (workspace_.update(measured_.z(), radians(0.5))) {
      workspace_clock_.start();
      changed = true;
    }
  }
  if (!changed) return;

  backdrop_ = QImage(size(), QImage::Format_ARGB32_Premultiplied);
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
}

void MechanismView::paintEvent(QPaintEvent*) {
  const QTransform w = world_to_widget();
  refresh_backdrop(w);  // grid, workspace, rails: redrawn only when they change
  QPainter p(this);
  p.drawImage(0, 0, backdrop_);
  p.setRenderHint(QPainter::Antialiasing);
  QFont small = font();
  small.setPointSize(8);
  p.setFont(small);

  // Planned path of the centre, and the target.
  if (path_.size() > 1) {
    QPainterPath path;
    path.moveTo(w.map(QPointF(path_.front().x(), path_.front().y())));
    for (const Pose& x : path_) path.lineTo(w.map(QPointF(x.x(), x.y())));
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(20, 60, 160), 2, Qt::DashLine));
    p.drawPath(path);
  }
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
  const QRectF band(8, 2, width() - 16, 20);
  const QString readout =
      QString("x %1 mm   y %2 mm   θ %3°%4")
          .arg(fixed(measured_.x() * 1000.0, 1), fixed(measured_.y() * 1000.0, 1),
               fixed(degrees(measured_.z()), 1), live_ ? "" : "   (no live data)");
  p.drawText(band, Qt::AlignLeft | Qt::AlignVCenter, readout);
}

}  // namespace archi::console
