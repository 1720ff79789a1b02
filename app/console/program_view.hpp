#pragma once
// A machining program's text with line numbers, its running line highlighted and an error
// marked at its line and column.
#include <QPlainTextEdit>

namespace archi::console {

class ProgramView : public QPlainTextEdit {
  Q_OBJECT
 public:
  explicit ProgramView(QWidget* parent = nullptr);

  void set_program_text(const QString& text);
  /// Highlights 1-based `line` as the one running, scrolling to it; ≤ 0 clears.
  void show_running_line(int line);
  int running_line() const { return running_line_; }
  /// Marks an error at 1-based `line` and `column` and puts the cursor there; ≤ 0 clears.
  void show_error(int line, int column);
  int error_line() const { return error_line_; }

  int line_number_width() const;
  void paint_line_numbers(QPaintEvent* event);

 protected:
  void resizeEvent(QResizeEvent* event) override;

 private:
  void refresh_selections();

  QWidget* numbers_ = nullptr;
  int running_line_ = 0;
  int error_line_ = 0;
  int error_column_ = 0;
};

}  // namespace archi::console
