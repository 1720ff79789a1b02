#include "program_view.hpp"

#include <QPainter>
#include <QStyledItemDelegate>

namespace archi::console {
namespace {

/// Paints a row: the line number in a grey gutter, then the text; the running line and an
/// error's line on their own background, the offending character in red.
class LineDelegate : public QStyledItemDelegate {
 public:
  explicit LineDelegate(ProgramView* view) : QStyledItemDelegate(view), view_(view) {}

  void paint(QPainter* p, const QStyleOptionViewItem& option,
             const QModelIndex& index) const override {
    const int line = index.row() + 1;
    const QRect r = option.rect;
    const int gutter = view_->line_number_width();
    const bool selected = (option.state & QStyle::State_Selected) != 0;
    QColor background = Qt::white;
    if (line == view_->running_line()) background = QColor(200, 220, 255);
    if (line == view_->error_line()) background = QColor(255, 215, 215);
    if (selected) background = QColor(255, 225, 160);
    p->fillRect(r, background);
    p->fillRect(QRect(r.left(), r.top(), gutter, r.height()), QColor(240, 240, 240));
    p->setFont(option.font);
    p->setPen(line == view_->error_line()     ? QColor(190, 0, 0)
              : line == view_->running_line() ? QColor(20, 60, 160)
                                              : QColor(130, 130, 130));
    p->drawText(QRect(r.left(), r.top(), gutter - 5, r.height()), Qt::AlignRight | Qt::AlignVCenter,
                QString::number(line));
    const QString text = index.data(Qt::DisplayRole).toString();
    const int x0 = r.left() + gutter + 4;
    const QFontMetrics fm(option.font);
    if (line == view_->error_line() && view_->error_column() > 0) {
      const int c = view_->error_column() - 1;
      const int x = x0 + fm.horizontalAdvance(text.left(c));
      const int w = c < text.size() ? fm.horizontalAdvance(text.at(c)) : fm.averageCharWidth();
      p->fillRect(QRect(x, r.top(), w, r.height()), QColor(230, 80, 80));
    }
    p->setPen(QColor(20, 20, 20));
    p->drawText(QRect(x0, r.top(), r.width() - (x0 - r.left()), r.height()),
                Qt::AlignLeft | Qt::AlignVCenter, text);
  }

  QSize sizeHint(const QStyleOptionViewItem& option, const QModelIndex&) const override {
    return {200, QFontMetrics(option.font).height() + 1};
  }

 private:
  ProgramView* view_;
};

}  // namespace

void ProgramLinesModel::set_text(std::shared_ptr<const ProgramText> text) {
  beginResetModel();
  text_ = std::move(text);
  endResetModel();
}

int ProgramLinesModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() || !text_ ? 0 : text_->lines();
}

QVariant ProgramLinesModel::data(const QModelIndex& index, int role) const {
  if (!text_ || !index.isValid() || role != Qt::DisplayRole) return {};
  return text_->line(index.row() + 1);
}

ProgramView::ProgramView(QWidget* parent) : QListView(parent) {
  setObjectName("programView");
  model_ = new ProgramLinesModel(this);
  setModel(model_);
  setItemDelegate(new LineDelegate(this));
  setUniformItemSizes(true);  // rows are never measured one by one: 10⁶ lines stay fast
  setSelectionMode(QAbstractItemView::SingleSelection);
  setEditTriggers(QAbstractItemView::NoEditTriggers);
  setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
  QFont mono("monospace");
  mono.setStyleHint(QFont::TypeWriter);
  mono.setPointSize(9);
  setFont(mono);
  connect(selectionModel(), &QItemSelectionModel::currentChanged, this,
          [this](const QModelIndex& current) { on_current_changed(current); });
}

int ProgramView::line_number_width() const {
  int digits = 1;
  for (int n = std::max(1, line_count()); n >= 10; n /= 10) ++digits;
  return 10 + fontMetrics().horizontalAdvance(QLatin1Char('9')) * std::max(3, digits);
}

int ProgramView::line_count() const { return model_->rowCount(); }

void ProgramView::set_program(std::shared_ptr<const ProgramText> text) {
  running_line_ = error_line_ = error_column_ = selected_line_ = 0;
  model_->set_text(std::move(text));
  // The model was reset: a new selection model is not made, but the old one is empty.
}

void ProgramView::set_program_text(const QString& text) {
  set_program(ProgramText::index(text.toUtf8()));
}

void ProgramView::scroll_to_line(int line) {
  if (line < 1 || line > line_count()) return;
  scrollTo(model_->index(line - 1), QAbstractItemView::PositionAtCenter);
}

void ProgramView::show_running_line(int line) {
  line = std::max(0, line);
  if (line == running_line_) return;
  running_line_ = line;
  viewport()->update();
  scroll_to_line(line);
}

void ProgramView::show_error(int line, int column) {
  error_line_ = std::max(0, line);
  error_column_ = std::max(0, column);
  viewport()->update();
  scroll_to_line(error_line_);
}

void ProgramView::select_line(int line) {
  selecting_ = true;
  if (line < 1 || line > line_count()) {
    clearSelection();
    selectionModel()->setCurrentIndex(QModelIndex(), QItemSelectionModel::Clear);
    selected_line_ = 0;
  } else {
    selectionModel()->setCurrentIndex(model_->index(line - 1), QItemSelectionModel::ClearAndSelect);
    selected_line_ = line;
    scroll_to_line(line);
  }
  selecting_ = false;
}

void ProgramView::on_current_changed(const QModelIndex& current) {
  selected_line_ = current.isValid() ? current.row() + 1 : 0;
  if (!selecting_) emit lineSelected(selected_line_);
}

}  // namespace archi::console
