#pragma once
// A few lines of text that change all the time (a live readout). A new text only repaints
// the widget: a QLabel would ask its parents to lay themselves out again on every change,
// which repaints the whole window. Its height is fixed to the lines; a line longer than the
// width is elided, and the tooltip holds the whole text.
#include <QString>
#include <QWidget>

namespace archi::console {

class LiveText : public QWidget {
  Q_OBJECT
 public:
  explicit LiveText(int lines, QWidget* parent = nullptr);

  /// Lines separated by '\n'; beyond the widget's line count they are cut. The tooltip is
  /// the text, then `note` if given.
  void set_text(const QString& text, const QString& note = {});
  const QString& text() const { return text_; }

  QSize sizeHint() const override;

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  int lines_;
  QString text_;
};

}  // namespace archi::console
