#include "drive_lamps.hpp"

#include <QPainter>
#include <QStringList>

#include <array>
#include <cstring>

namespace archi::console {
namespace {

enum class Lamp { not_wired, quiet, alarm, notice };

QColor color_of(Lamp lamp) {
  switch (lamp) {
    case Lamp::not_wired:
      return QColor(190, 190, 190);
    case Lamp::quiet:
      return QColor(30, 122, 50);
    case Lamp::alarm:
      return QColor(208, 0, 0);
    case Lamp::notice:
      return QColor(200, 100, 0);
  }
  return Qt::gray;
}

Lamp lamp(std::uint8_t wired, std::uint8_t active, int drive, Lamp when_active) {
  const auto bit = static_cast<std::uint8_t>(1u << drive);
  if (!(wired & bit)) return Lamp::not_wired;
  return (active & bit) ? when_active : Lamp::quiet;
}

/// One drive's four lamps, in the order they are drawn, with their names and words.
struct DriveLamp {
  const char* label;
  const char* quiet;
  const char* active;
  Lamp state;
};
std::array<DriveLamp, 4> drive_lamps(const DriveInputs& in, int d) {
  return {
      {{"AMP", "amplifier ok", "amplifier fault",
        lamp(in.amplifier_fault_wired, in.amplifier_fault, d, Lamp::alarm)},
       {"LIM", "limit off", "limit switch active", lamp(in.limit_wired, in.limit, d, Lamp::alarm)},
       {"HOME", "home off", "home switch active", lamp(in.home_wired, in.home, d, Lamp::notice)},
       {"ENC", "encoder ok", "encoder lost",
        lamp(in.encoder_fault_wired, in.encoder_lost, d, Lamp::alarm)}}};
}

Lamp chain_lamp(const DriveInputs& in) {
  if (!in.estop_chain_wired) return Lamp::not_wired;
  return in.estop_chain_open ? Lamp::alarm : Lamp::quiet;
}

}  // namespace

DriveLamps::DriveLamps(QWidget* parent) : QWidget(parent) {
  setObjectName("driveLamps");
  setSizePolicy(QSizePolicy::Fixed, QSizePolicy::Fixed);
  setFixedSize(sizeHint());
}

bool DriveLamps::any_wired(const DriveInputs& in) {
  return in.estop_chain_wired || in.amplifier_fault_wired || in.limit_wired || in.home_wired ||
         in.encoder_fault_wired;
}

void DriveLamps::show_inputs(const DriveInputs& inputs) {
  if (std::memcmp(&inputs, &inputs_, sizeof inputs) == 0) return;
  inputs_ = inputs;
  setToolTip(describe() +
             "\n\ngreen: wired and quiet · red: fault or limit · amber: home switch active · "
             "grey: not wired");
  update();
}

QString DriveLamps::describe() const {
  const Lamp chain = chain_lamp(inputs_);
  QStringList parts;
  parts << QString("e-stop chain %1")
               .arg(chain == Lamp::not_wired ? "not wired"
                    : chain == Lamp::alarm   ? "open"
                                             : "closed");
  for (int d = 0; d < kDrives; ++d) {
    QStringList words;
    for (const DriveLamp& l : drive_lamps(inputs_, d))
      words << (l.state == Lamp::not_wired
                    ? QString("%1 not wired").arg(QString(l.quiet).section(' ', 0, 0))
                    : QString(l.state == Lamp::quiet ? l.quiet : l.active));
    parts << QString("drive %1: %2").arg(d + 1).arg(words.join(", "));
  }
  return parts.join("; ");
}

QSize DriveLamps::sizeHint() const {
  const QFontMetrics m = fontMetrics();
  // "E-STOP ●" then per drive "D1 ●●●●", on two lines: the lamps' names over them.
  const int drive = m.horizontalAdvance("HOME") * 4 + m.horizontalAdvance("D4") + 6;
  return {m.horizontalAdvance("E-STOP") + 12 + kDrives * drive, 2 * m.lineSpacing() + 2};
}

void DriveLamps::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  QFont small = font();
  small.setPointSizeF(small.pointSizeF() * 0.8);
  p.setFont(small);
  const QFontMetrics m(small);
  const int line = fontMetrics().lineSpacing();
  const int radius = m.height() / 2 - 1;
  auto draw = [&](int x, int width, const QString& label, Lamp state) {
    p.setPen(palette().color(QPalette::WindowText));
    p.drawText(QRect(x, 0, width, line), Qt::AlignCenter, label);
    const QPoint centre(x + width / 2, line + line / 2);
    p.setPen(QPen(color_of(state).darker(130), 1));
    p.setBrush(state == Lamp::not_wired ? Qt::NoBrush : QBrush(color_of(state)));
    p.drawEllipse(centre, radius, radius);
  };
  int x = 0;
  const int chain_width = fontMetrics().horizontalAdvance("E-STOP") + 6;
  draw(x, chain_width, "E-STOP", chain_lamp(inputs_));
  x += chain_width + 6;
  const int width = fontMetrics().horizontalAdvance("HOME");
  for (int d = 0; d < kDrives; ++d) {
    p.setPen(palette().color(QPalette::WindowText));
    const int number = fontMetrics().horizontalAdvance("D4") + 6;
    p.drawText(QRect(x, line, number, line), Qt::AlignCenter, QString("D%1").arg(d + 1));
    x += number;
    for (const DriveLamp& l : drive_lamps(inputs_, d)) {
      draw(x, width, l.label, l.state);
      x += width;
    }
  }
}

}  // namespace archi::console
