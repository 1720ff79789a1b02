#pragma once
// Titles and axis labels of the console's plots, in a smaller type than the widgets'.
#include <qwt_text.h>

#include <QFont>
#include <QString>

namespace archi::console {

inline QwtText small_text(const QString& text, int point_size) {
  QwtText t(text);
  QFont f = t.font();
  f.setPointSize(point_size);
  t.setFont(f);
  return t;
}

}  // namespace archi::console
