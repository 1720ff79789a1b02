#pragma once
// The Program tab: load a G-code file, see it with its errors at their line and column,
// run it (start, pause, resume, stop) with a feed override, and follow the running line.
// Under the program, its programmed and planned feed along the path (program_feed_plot.hpp).
// A large program (over kBackgroundBytes) is read and parsed in the background with its
// progress shown and a Cancel button; only its text is kept, not its parsed lines. Planning and
// checking the whole motion always runs in the background, and keeps only what is shown and how to
// run it (checked_program.hpp), in memory bounded whatever the program's length. A result is shown
// only if it still matches what is loaded, from where, under which strategy; an outdated check is
// cancelled.
#include <QFutureWatcher>
#include <QString>
#include <QWidget>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/program/parse_program.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/protocol/status.hpp"
#include "archi/protocol/work_offsets.hpp"
#include "checked_program.hpp"
#include "program_text.hpp"

class QCheckBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSlider;
class QTimer;

namespace archi::console {

class LiveText;
class ProgramFeedPlot;
class ProgramView;

/// A program read and parsed (on any thread): its text, not its blocks (checked_program.hpp).
struct LoadedProgram {
  std::shared_ptr<const ProgramText> text;
  bool parsed = false;  ///< every line parsed
  ProgramError error;   ///< when not
  bool cancelled = false;
};

class ProgramPanel : public QWidget {
  Q_OBJECT
 public:
  /// Programs larger than this are read and parsed in the background.
  static constexpr qint64 kBackgroundBytes = 256 * 1024;

  ProgramPanel(const MachineConfig& config, QWidget* parent = nullptr);
  ~ProgramPanel() override;

  /// Reads and parses a program file, then checks it in the background from where it would
  /// run. False when it cannot be read or parsed; the error is shown at its line and column
  /// (a refusal by the check is shown when the check ends: checked()). A large file is read
  /// and parsed in the background: true then means "loading" (loading(), loaded()).
  bool load_file(const QString& path);
  /// The same from text; `name` for the title.
  bool load_text(const QString& text, const QString& name);
  /// A background load is running.
  bool loading() const;
  /// Ends a background load; nothing stays loaded.
  void cancel_loading();

  /// The loaded program as checked from `start` under the current strategy (its segments to
  /// run: CheckedProgram::to_run), or null when the check from there has not ended, or refused
  /// it.
  const CheckedProgram* checked_plan(const Pose& start) const;
  /// A check of the loaded program from `start` to run on another thread (for the
  /// comparison), or nothing when no program is loaded.
  std::function<ProgramCheck()> planning_job(const Pose& start) const;
  /// Changes with each program loaded.
  std::uint64_t program_generation() const { return program_generation_; }
  /// The check of the loaded program is still running.
  bool checking() const { return checking_; }

  /// Where the program would start: the current setpoint (update while at rest); a loaded
  /// program is checked again from there.
  void set_start(const Pose& setpoint);
  void set_strategy(Strategy strategy, double preload_N);
  /// Loads the program from 1-based `line` on (run_from_line.hpp: a rapid approach from the
  /// start, then that line and the rest), checked in the background like the whole program;
  /// Start then runs that. 0: the whole program again. A new program starts whole.
  void set_from_line(int line);
  int from_line() const { return from_line_; }
  /// The core's work offsets (its status); a loaded program is checked again when they change.
  void set_work_offsets(const WorkOffsets& offsets);
  /// From telemetry: the program line running (−1 none) and the core's program state.
  void show_progress(int line, ProgramState state);
  /// The core's program queue: checked segments ahead, streaming, holds for want of a part.
  void show_queue(const StatusSnapshot& status);
  QString queue_text() const;
  /// The highest feed the core grants the running or ready motion (StatusSnapshot::feed_limit).
  void show_feed_limit(double limit);
  /// The core's single block mode (StatusSnapshot::single_block): the box follows it.
  void show_single_block(bool on);
  /// Grey out or enable the run controls (no core, machine not enabled).
  void set_commands_enabled(bool on);

  bool loaded() const { return program_ != nullptr; }
  QString error_text() const;
  /// What the panel says of the loaded program ("Ready: …", "Checking …", a refusal).
  QString status_text() const;
  ProgramView* view() const { return view_; }
  double feed_override() const;
  /// At the display rate, beside the feed slider: the feed achieved (the trajectory's rate,
  /// 0..1, and the path speed, m/s) and the spindle as the program commands it.
  void show_motion(double achieved_feed, double path_speed_m_s, bool spindle_on,
                   double spindle_rpm);
  QString motion_text() const;
  QPushButton* start_button() const { return run_start_; }
  QPushButton* pause_button() const { return pause_; }
  QPushButton* resume_button() const { return resume_; }
  QPushButton* stop_button() const { return stop_; }
  QPushButton* run_from_button() const { return run_from_; }
  /// Checks run in the background so far: one per input not checked before (the results
  /// of the last two, of programs up to kRememberedSegments, are kept and shown at once).
  std::uint64_t checks_run() const { return checks_run_; }
  static constexpr std::size_t kRememberedSegments = 20000;

 signals:
  void startRequested();
  void pauseRequested();
  void resumeRequested();
  void stopRequested();
  void feedOverrideChanged(double ratio);
  /// The operator ticked or cleared Single block (the core owns the mode).
  void singleBlockChanged(bool on);
  /// The loaded program's planned path, for the backplot (empty when nothing is loaded).
  void backplotChanged(const archi::console::Backplot& backplot);
  /// The background check of the loaded program has ended.
  void checked();
  /// A load has ended: parsed (ok), or an error, or cancelled.
  void loadFinished(bool ok);

 private:
  void show_error(const ProgramError& e);
  void show_ok(const QString& text);
  void update_buttons();
  /// Starts (or queues) the check of the loaded program from start_.
  void recheck();
  /// Runs the check of generation_ from start_ (cancelled once generation_ moves on).
  void start_check();
  void on_checked();
  /// Shows the check of the loaded program from `from`.
  void show_checked(CheckedProgram c, const Pose& from);
  /// What a check's result depends on.
  struct Inputs {
    std::uint64_t program = 0;  ///< program_generation_
    int from_line = 0;
    Pose start;
    Strategy strategy = Strategy::min_infinity;
    double preload_N = 0.0;
    FeedPlanning feed = FeedPlanning::programmed;
    WorkOffsets offsets;
    bool operator==(const Inputs& o) const;
  };
  Inputs inputs() const;
  /// Forgets the loaded program and any load or check under way; a new one is coming.
  void begin_load(const QString& name);
  bool finish_load(LoadedProgram loaded);
  void start_background_load(
      std::function<LoadedProgram(const std::atomic<bool>&, std::atomic<int>&)> job);
  void show_load_progress();
  QString from_line_text() const;  ///< " from line N", or "" for the whole program
  /// The feed label: what the slider asks, and what the core grants when that is less.
  void show_feed();

  MachineConfig config_;
  WorkOffsets offsets_;
  Pose start_;
  /// The program, when it parsed: its text, shared with the view and the checks (which parse
  /// its lines as they plan them), never copied.
  std::shared_ptr<const ProgramText> program_;
  int from_line_ = 0;  ///< the line it runs from, 0 for all of it
  QString error_;
  bool commands_enabled_ = false;
  double feed_limit_ = 1.0;  ///< StatusSnapshot::feed_limit
  std::uint64_t program_generation_ = 0;
  std::uint64_t generation_ = 0;  ///< of program, start and strategy; older checks are stale
  std::uint64_t running_generation_ = 0;
  Pose running_start_;
  Inputs running_inputs_;
  std::deque<std::pair<Inputs, CheckedProgram>> remembered_;  ///< the newest first, at most 2
  std::uint64_t checks_run_ = 0;
  bool checking_ = false;
  bool queued_ = false;                    ///< a newer check is wanted when the running one ends
  std::optional<CheckedProgram> checked_;  ///< the current check's result, if it ended ok
  Pose checked_start_;
  QFutureWatcher<CheckedProgram> watcher_;
  /// The generation the check should be of: a running check of another one is cancelled.
  std::shared_ptr<std::atomic<std::uint64_t>> wanted_generation_;
  QFutureWatcher<LoadedProgram> load_watcher_;
  std::shared_ptr<std::atomic<bool>> load_cancel_;
  std::shared_ptr<std::atomic<int>> load_permille_;
  std::uint64_t load_generation_ = 0;
  QTimer* load_timer_ = nullptr;
  QProgressBar* load_progress_ = nullptr;
  QPushButton* cancel_load_ = nullptr;
  ProgramState core_state_ = ProgramState::empty;
  QLabel* title_ = nullptr;
  ProgramView* view_ = nullptr;
  QLabel* status_ = nullptr;
  QPushButton* open_ = nullptr;
  QPushButton* run_start_ = nullptr;
  QPushButton* pause_ = nullptr;
  QPushButton* resume_ = nullptr;
  QPushButton* stop_ = nullptr;
  QPushButton* run_from_ = nullptr;
  QSlider* feed_ = nullptr;
  QCheckBox* single_block_ = nullptr;
  QCheckBox* time_optimal_ = nullptr;  ///< the feed: time-optimal, or the programmed F
  QLabel* feed_text_ = nullptr;
  LiveText* motion_ = nullptr;
  LiveText* queue_ = nullptr;
  ProgramFeedPlot* feed_plot_ = nullptr;
};

}  // namespace archi::console
