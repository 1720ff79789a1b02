#pragma once
// The Comparison tab: runs one motion under each strategy (ComparisonRunner), overlays their
// drive forces and internal forces, and shows the paper's table beside the measured one.
// Exports the page as PNG and the recorded data as CSV.
#include <QWidget>
#include <functional>
#include <optional>
#include <vector>

#include "archi/trajectory/segment.hpp"
#include "comparison_runner.hpp"

class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;
class QwtPlot;

namespace archi::console {

class ComparisonView : public QWidget {
  Q_OBJECT
 public:
  /// `program_motion` gives the loaded program's motion planned from the paper's start pose,
  /// or nothing (with the reason) when no program is ready.
  using ProgramMotion = std::function<std::optional<std::vector<Segment>>(QString* why)>;
  ComparisonView(ComparisonRunner& runner, ProgramMotion program_motion, QWidget* parent = nullptr);

  /// Starts the comparison; asks first when the core does not drive the simulated plant
  /// (`simulated` false). False if it could not begin (the reason is shown).
  bool run(bool simulated, double preload_N);
  bool write_png(const QString& path) const;
  bool write_csv(const QString& path, QString* error) const;
  void set_commands_enabled(bool on);
  /// The table as shown, row per strategy (for tests and the report).
  QString table_text() const;

 signals:
  /// The view needs to know the plant and preload to run: the owner calls run().
  void runRequested();
  void finished(bool ok);

 private:
  void show_results();
  void draw_curves();

  ComparisonRunner& runner_;
  ProgramMotion program_motion_;
  QComboBox* motion_ = nullptr;
  QComboBox* curves_ = nullptr;
  QPushButton* run_ = nullptr;
  QPushButton* png_ = nullptr;
  QPushButton* csv_ = nullptr;
  QLabel* progress_ = nullptr;
  QwtPlot* forces_ = nullptr;
  QwtPlot* internal_ = nullptr;
  QTableWidget* table_ = nullptr;
  QWidget* page_ = nullptr;  ///< what the PNG shows: plots and table
};

}  // namespace archi::console
