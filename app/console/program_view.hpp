#pragma once
// A machining program's text as a list of lines over a model (fast for 10⁶ lines: only the
// visible rows are ever laid out), with line numbers, the running line highlighted, an error
// marked at its line and column, and a line picked by the operator (shown on the backplot).
#include <QAbstractListModel>
#include <QListView>
#include <memory>

#include "program_text.hpp"

namespace archi::console {

/// The lines of a ProgramText as rows (row r is line r + 1).
class ProgramLinesModel : public QAbstractListModel {
  Q_OBJECT
 public:
  using QAbstractListModel::QAbstractListModel;
  void set_text(std::shared_ptr<const ProgramText> text);
  const ProgramText* text() const { return text_.get(); }
  int rowCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;

 private:
  std::shared_ptr<const ProgramText> text_;
};

class ProgramView : public QListView {
  Q_OBJECT
 public:
  explicit ProgramView(QWidget* parent = nullptr);

  void set_program(std::shared_ptr<const ProgramText> text);
  void set_program_text(const QString& text);  ///< small texts; indexes on the calling thread
  int line_count() const;

  /// Highlights 1-based `line` as the one running, scrolling to it; ≤ 0 clears.
  void show_running_line(int line);
  int running_line() const { return running_line_; }
  /// Marks an error at 1-based `line` and `column` and scrolls there; ≤ 0 clears.
  void show_error(int line, int column);
  int error_line() const { return error_line_; }
  int error_column() const { return error_column_; }
  /// Selects 1-based `line` (from the backplot) and scrolls to it, without emitting
  /// lineSelected; ≤ 0 clears.
  void select_line(int line);
  /// The line the operator picked, 0 for none.
  int selected_line() const { return selected_line_; }

  int line_number_width() const;

 signals:
  /// The operator picked a line (click, keys).
  void lineSelected(int line);

 private:
  void on_current_changed(const QModelIndex& current);
  void scroll_to_line(int line);

  ProgramLinesModel* model_ = nullptr;
  int running_line_ = 0;
  int error_line_ = 0;
  int error_column_ = 0;
  int selected_line_ = 0;
  bool selecting_ = false;  ///< select_line() in progress: no lineSelected
};

}  // namespace archi::console
