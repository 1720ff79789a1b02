#pragma once
// The Program tab: load a G-code file, see it with its errors at their line and column,
// run it (start, pause, resume, stop) with a feed override, and follow the running line.
#include <QString>
#include <QWidget>
#include <optional>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/trajectory/segment.hpp"

class QLabel;
class QPushButton;
class QSlider;

namespace archi::console {

class ProgramView;

class ProgramPanel : public QWidget {
  Q_OBJECT
 public:
  ProgramPanel(const MachineConfig& config, QWidget* parent = nullptr);

  /// Reads, parses and checks a program file (from `start`, where it would run from).
  /// False when it cannot run; the error is shown at its line and column.
  bool load_file(const QString& path);
  /// The same from text; `name` for the title.
  bool load_text(const QString& text, const QString& name);

  /// Plans the loaded program from `start` (the current setpoint) and checks the whole
  /// motion as the core will. The segments, or nothing with the error shown.
  std::optional<std::vector<Segment>> plan_from(const Pose& start);

  /// Where the program would start: the current setpoint (update while at rest); a loaded
  /// program is checked again from there.
  void set_start(const Pose& setpoint);
  void set_strategy(Strategy strategy, double preload_N);
  /// From telemetry: the program line running (−1 none) and the core's program state.
  void show_progress(int line, ProgramState state);
  /// Grey out or enable the run controls (no core, machine not enabled).
  void set_commands_enabled(bool on);

  bool loaded() const { return parsed_.has_value(); }
  QString error_text() const;
  ProgramView* view() const { return view_; }
  double feed_override() const;
  QPushButton* start_button() const { return run_start_; }
  QPushButton* pause_button() const { return pause_; }
  QPushButton* resume_button() const { return resume_; }
  QPushButton* stop_button() const { return stop_; }

 signals:
  void startRequested();
  void pauseRequested();
  void resumeRequested();
  void stopRequested();
  void feedOverrideChanged(double ratio);
  /// The planned path of C, for the mechanism view (empty when nothing is loaded).
  void previewChanged(const std::vector<archi::Pose>& path);

 private:
  void show_error(const ProgramError& e);
  void show_ok(const QString& text);
  void update_buttons();

  MachineConfig config_;
  Pose start_;
  std::optional<Program> parsed_;
  QString error_;
  bool commands_enabled_ = false;
  ProgramState core_state_ = ProgramState::empty;
  QLabel* title_ = nullptr;
  ProgramView* view_ = nullptr;
  QLabel* status_ = nullptr;
  QPushButton* open_ = nullptr;
  QPushButton* run_start_ = nullptr;
  QPushButton* pause_ = nullptr;
  QPushButton* resume_ = nullptr;
  QPushButton* stop_ = nullptr;
  QSlider* feed_ = nullptr;
  QLabel* feed_text_ = nullptr;
};

}  // namespace archi::console
