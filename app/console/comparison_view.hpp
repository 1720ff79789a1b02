#pragma once
// The Comparison tab: runs one motion under each strategy (ComparisonRunner), overlays their
// drive forces and internal forces, and shows the paper's table beside the measured one.
// Beside them, the paper's move's time-optimal cycle time per strategy (planned in the
// background for the console's machine): the same path, the same force limit, a shorter
// cycle under the minimum infinity norm. Exports the page as PNG and the recorded data as CSV.
#include <QFutureWatcher>
#include <QWidget>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/trajectory/segment.hpp"
#include "comparison_runner.hpp"
#include "program_panel.hpp"

class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;
class QwtPlot;

namespace archi::console {

class ComparisonView : public QWidget {
  Q_OBJECT
 public:
  /// Where the loaded program comes from: `job` gives its planning and check from the paper's
  /// start pose (run in the background), or nothing with the reason when none is loaded;
  /// `generation` changes with each program loaded.
  struct ProgramSource {
    std::function<std::function<ProgramCheck()>(QString* why)> job;
    std::function<std::uint64_t()> generation;
  };
  ComparisonView(ComparisonRunner& runner, ProgramSource program, const MachineConfig& config,
                 QWidget* parent = nullptr);

  /// Starts the comparison; asks first when the core does not drive the simulated plant
  /// (`simulated` false). For the loaded program, its check runs first in the background and
  /// the comparison starts when it passes, if the program is still the one loaded. False if
  /// it could not begin (the reason is shown).
  bool run(bool simulated, double preload_N);
  bool write_png(const QString& path) const;
  bool write_csv(const QString& path, QString* error) const;
  void set_commands_enabled(bool on);
  /// The table as shown, row per strategy (for tests and the report).
  QString table_text() const;
  /// The paper's move's time-optimal cycle time per strategy (s, 0: refused), once planned.
  const std::optional<std::array<double, kStrategies>>& cycle_times() const { return cycle_times_; }

 signals:
  /// The view needs to know the plant and preload to run: the owner calls run().
  void runRequested();
  void finished(bool ok);
  /// The cycle times are planned (cycle_times()).
  void cycleTimesPlanned();

 private:
  void show_results();
  void draw_curves();
  bool begin(std::vector<Segment> motion, bool simulated, double preload_N);
  void on_program_checked();

  ComparisonRunner& runner_;
  ProgramSource program_;
  QFutureWatcher<ProgramCheck> check_;
  QFutureWatcher<std::array<double, kStrategies>> cycles_;
  std::optional<std::array<double, kStrategies>> cycle_times_;
  struct Pending {
    std::uint64_t generation = 0;
    bool simulated = true;
    double preload_N = 0.0;
  } pending_;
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
