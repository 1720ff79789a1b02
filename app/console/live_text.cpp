#include "live_text.hpp"

#include <QPainter>

namespace archi::console {

LiveText::LiveText(int lines, QWidget* parent) : QWidget(parent), lines_(lines) {
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  setFixedHeight(lines_ * fontMetrics().lineSpacing() + 2);
}

void LiveText::set_text(const QString& text, const QString& note) {
  if (text == text_) return;
  text_ = text;
  setToolTip(note.isEmpty() ? text_ : text_ + "\n\n" + note);
  update();
}

QSize LiveText::sizeHint() const {
  return {40 * fontMetrics().averageCharWidth(), lines_ * fontMetrics().lineSpacing() + 2};
}

void LiveText::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setPen(
      palette().color(isEnabled() ? QPalette::Active : QPalette::Disabled, QPalette::WindowText));
  const QFontMetrics m = fontMetrics();
  const QStringList lines = text_.split('\n');
  for (int i = 0; i < lines_ && i < lines.size(); ++i)
    p.drawText(QPoint(0, 1 + i * m.lineSpacing() + m.ascent()),
               m.elidedText(lines[i], Qt::ElideRight, width()));
}

}  // namespace archi::console
