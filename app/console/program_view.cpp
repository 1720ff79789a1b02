#include "program_view.hpp"

#include <QPainter>
#include <QTextBlock>

namespace archi::console {
namespace {

/// The gutter at the left, painted by the view.
class LineNumbers : public QWidget {
 public:
  explicit LineNumbers(ProgramView* view) : QWidget(view), view_(view) {}
  QSize sizeHint() const override { return {view_->line_number_width(), 0}; }

 protected:
  void paintEvent(QPaintEvent* event) override { view_->paint_line_numbers(event); }

 private:
  ProgramView* view_;
};

}  // namespace

ProgramView::ProgramView(QWidget* parent) : QPlainTextEdit(parent) {
  setReadOnly(true);
  setLineWrapMode(QPlainTextEdit::NoWrap);
  QFont mono("monospace");
  mono.setStyleHint(QFont::TypeWriter);
  mono.setPointSize(9);
  setFont(mono);
  numbers_ = new LineNumbers(this);
  connect(this, &QPlainTextEdit::blockCountChanged, this,
          [this] { setViewportMargins(line_number_width(), 0, 0, 0); });
  connect(this, &QPlainTextEdit::updateRequest, this, [this](const QRect& rect, int dy) {
    if (dy)
      numbers_->scroll(0, dy);
    else
      numbers_->update(0, rect.y(), numbers_->width(), rect.height());
  });
  setViewportMargins(line_number_width(), 0, 0, 0);
}

int ProgramView::line_number_width() const {
  int digits = 1;
  for (int n = std::max(1, blockCount()); n >= 10; n /= 10) ++digits;
  return 10 + fontMetrics().horizontalAdvance(QLatin1Char('9')) * std::max(3, digits);
}

void ProgramView::resizeEvent(QResizeEvent* event) {
  QPlainTextEdit::resizeEvent(event);
  const QRect cr = contentsRect();
  numbers_->setGeometry(QRect(cr.left(), cr.top(), line_number_width(), cr.height()));
}

void ProgramView::paint_line_numbers(QPaintEvent* event) {
  QPainter p(numbers_);
  p.fillRect(event->rect(), QColor(240, 240, 240));
  QTextBlock block = firstVisibleBlock();
  int top = qRound(blockBoundingGeometry(block).translated(contentOffset()).top());
  while (block.isValid() && top <= event->rect().bottom()) {
    const int bottom = top + qRound(blockBoundingRect(block).height());
    const int line = block.blockNumber() + 1;
    if (block.isVisible() && bottom >= event->rect().top()) {
      p.setPen(line == error_line_     ? QColor(190, 0, 0)
               : line == running_line_ ? QColor(20, 60, 160)
                                       : QColor(130, 130, 130));
      p.drawText(0, top, numbers_->width() - 5, fontMetrics().height(), Qt::AlignRight,
                 QString::number(line));
    }
    block = block.next();
    top = bottom;
  }
}

void ProgramView::set_program_text(const QString& text) {
  running_line_ = error_line_ = error_column_ = 0;
  setPlainText(text);
  refresh_selections();
}

void ProgramView::show_running_line(int line) {
  line = std::max(0, line);
  if (line == running_line_) return;
  running_line_ = line;
  refresh_selections();
  if (line > 0) {
    QTextCursor c(document()->findBlockByNumber(line - 1));
    setTextCursor(c);
    centerCursor();
  }
}

void ProgramView::show_error(int line, int column) {
  error_line_ = std::max(0, line);
  error_column_ = std::max(0, column);
  refresh_selections();
  if (error_line_ > 0) {
    QTextCursor c(document()->findBlockByNumber(error_line_ - 1));
    c.movePosition(QTextCursor::Right, QTextCursor::MoveAnchor, std::max(0, error_column_ - 1));
    setTextCursor(c);
    centerCursor();
  }
}

void ProgramView::refresh_selections() {
  QList<QTextEdit::ExtraSelection> selections;
  auto line_selection = [&](int line, const QColor& color) {
    QTextEdit::ExtraSelection s;
    s.format.setBackground(color);
    s.format.setProperty(QTextFormat::FullWidthSelection, true);
    s.cursor = QTextCursor(document()->findBlockByNumber(line - 1));
    selections.append(s);
  };
  if (running_line_ > 0) line_selection(running_line_, QColor(200, 220, 255));
  if (error_line_ > 0) {
    line_selection(error_line_, QColor(255, 215, 215));
    if (error_column_ > 0) {  // the offending character itself
      QTextEdit::ExtraSelection s;
      s.format.setBackground(QColor(230, 80, 80));
      s.format.setForeground(Qt::white);
      s.cursor = QTextCursor(document()->findBlockByNumber(error_line_ - 1));
      s.cursor.movePosition(QTextCursor::Right, QTextCursor::MoveAnchor, error_column_ - 1);
      s.cursor.movePosition(QTextCursor::Right, QTextCursor::KeepAnchor);
      selections.append(s);
    }
  }
  setExtraSelections(selections);
  numbers_->update();
}

}  // namespace archi::console
