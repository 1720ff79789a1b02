#include "force_gauges.hpp"

#include <qwt_thermo.h>

#include <QGridLayout>
#include <QLabel>
#include <algorithm>
#include <cmath>

#include "palette.hpp"
#include "qt_text.hpp"

namespace archi::console {

ForceGauges::ForceGauges(double force_limit_N, QWidget* parent) : QWidget(parent) {
  setAutoFillBackground(true);  // opaque: a gauge's repaint stops here, not at the tab frame
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(4, 4, 4, 4);
  grid->setHorizontalSpacing(2);
  auto* title = new QLabel(QString("Drive force |F| (N)\nred above %1 N").arg(force_limit_N));
  title->setAlignment(Qt::AlignCenter);
  title->setWordWrap(true);
  grid->addWidget(title, 0, 0, 1, 4);
  QFont scale_font = font();
  scale_font.setPointSize(7);
  for (int d = 0; d < 4; ++d) {
    auto* name = new QLabel(QString("F%1").arg(d + 1));
    name->setAlignment(Qt::AlignCenter);
    name->setStyleSheet(QString("font-weight: bold; color: %1").arg(drive_color(d).name()));
    auto* t = new QwtThermo();
    t->setOrientation(Qt::Vertical);
    t->setScalePosition(d == 0 ? QwtThermo::LeadingScale : QwtThermo::NoScale);
    t->setScale(0.0, std::ceil(force_limit_N * 1.1 / 100.0) * 100.0);
    t->setAlarmLevel(force_limit_N);
    t->setAlarmEnabled(true);
    t->setAlarmBrush(limit_color());
    t->setFillBrush(drive_color(d));
    t->setPipeWidth(14);
    t->setFont(scale_font);
    t->setMinimumHeight(120);
    auto* value = new QLabel("0 N");
    value->setAlignment(Qt::AlignCenter);
    // A fixed size: a new text 30 times a second must not lay out the window again (a
    // label of changing width re-lays out every parent up to the main window, and repaints
    // it whole).
    value->setFixedSize(std::max(44, value->fontMetrics().horizontalAdvance("−0000 ") + 6),
                        value->fontMetrics().height() + 4);
    grid->addWidget(name, 1, d);
    grid->addWidget(t, 2, d, Qt::AlignHCenter);
    grid->addWidget(value, 3, d);
    thermo_[d] = t;
    value_[d] = value;
  }
  grid->setRowStretch(2, 1);
}

void ForceGauges::show_forces(const std::array<double, 4>& force_N) {
  for (int d = 0; d < 4; ++d) {
    QwtThermo* t = thermo_[d];
    // The level to a pixel of the pipe (QwtThermo repaints on any change of its value); the
    // pipe is shorter than the widget, so a pixel of the widget is finer than one of the pipe.
    const double range = t->upperBound() - t->lowerBound();
    const double per_pixel = range / std::max(1, t->height());
    const double force = std::abs(force_N[d]);
    double level = std::round(force / per_pixel) * per_pixel;
    // Never on the wrong side of the alarm level for the sake of a pixel.
    const double alarm = t->alarmLevel();
    level = force >= alarm ? std::max(level, alarm) : std::min(level, std::nextafter(alarm, 0.0));
    if (level != t->value()) {
      t->setValue(level);
      ++pipe_changes_;
    }
    const QString magnitude = fixed(std::abs(force_N[d]), 0);
    value_[d]->setText(magnitude == "0" ? magnitude : (force_N[d] < 0 ? "−" : "+") + magnitude);
  }
}

double ForceGauges::shown(int drive) const { return thermo_[drive & 3]->value(); }

}  // namespace archi::console
