#pragma once
// The operator console's window: the state bar on top; under it the machine (controls in a
// side panel with Jog / Move / Program / Strategy tabs, the mechanism view, force gauges and
// live plots) and the strategy comparison as its own tab. Every command goes through the
// MachineLink; losing the core greys every command out at once.
#include <QElapsedTimer>
#include <QMainWindow>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/command.hpp"
#include "archi/protocol/program_feed.hpp"
#include "archi/trajectory/feed_constraints.hpp"
#include "jog_controller.hpp"
#include "sample_ring.hpp"
#include "telemetry_recorder.hpp"

class QLabel;
class QPushButton;
class QTabWidget;
class QTimer;

namespace archi::console {

class ComparisonRunner;
class ComparisonView;
class ForceGauges;
class JogPanel;
class LivePlots;
class MachineLink;
class MechanismView;
class MovePlanner;
class ProgramPanel;
class StateBar;
class StrategyPanel;
class WorkOffsetBar;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  MainWindow(const MachineConfig& config, MachineLink& link, QWidget* parent = nullptr);
  ~MainWindow() override;

  enum class ControlTab { jog = 0, move = 1, program = 2, strategy = 3 };
  void show_control_tab(ControlTab tab);
  void show_comparison(bool on);

  /// The machine moves, jogs or runs a program (closing the window asks first).
  bool machine_in_motion() const;
  /// Closing was confirmed and waits for the machine to come to rest.
  bool closing() const { return closing_; }

  /// Shown with the reason while no core answers (e.g. "waiting for the core service").
  void set_offline_hint(const QString& hint);

  /// Commands are possible at all: a core is connected.
  bool commands_available() const;

  /// Starts the comparison with the Strategy tab's preload (asks first on real hardware).
  bool run_comparison();

  /// Starts or stops recording telemetry to CSV.
  bool start_recording(const QString& path, QString* error);
  void stop_recording();

  /// What the unattended console drives (console_app.cpp's --demo/--screenshot script,
  /// demo_script.cpp, the console benchmark). Everything else, tests included, finds the
  /// window's parts by object name (the names are set in main_window.cpp).
  MovePlanner* planner() const { return planner_; }
  ProgramPanel* program_panel() const { return program_; }
  LivePlots* plots() const { return plots_; }
  MechanismView* mechanism() const { return mechanism_; }
  ComparisonView* comparison() const { return comparison_view_; }
  ComparisonRunner& comparison_runner() { return *comparison_runner_; }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void on_connection(bool up);
  void on_telemetry();
  void on_status();
  /// Gauges and mechanism view at ~30 Hz, whatever the telemetry poll rate.
  void refresh_views();
  void on_command(CommandKind kind, const CommandReply& reply);
  void update_controls();
  /// The mechanism view previews what the shown tab would run: the move, or the program.
  void show_preview();
  void start_program();
  /// Loads `segments` as the core's program and starts it at `feed_override` (the Move tab's
  /// fastest move, the Program tab's Start): nothing starts after a refusal or an E-STOP.
  void run_program(std::vector<Segment> segments, double feed_override);
  void run_program(std::function<std::unique_ptr<SegmentSource>()> segments, double feed_override);
  std::function<void(const CommandReply&)> start_when_loaded(double feed_override);
  void estop();
  void close_when_at_rest();

  MachineConfig config_;
  MachineLink& link_;
  JogController* jog_ = nullptr;
  ComparisonRunner* comparison_runner_ = nullptr;
  TelemetryRecorder recorder_;
  std::optional<CoreState> last_state_;
  struct Preview {
    std::vector<Pose> path;
    std::vector<FeedLimit> limits;  ///< per path point, for a fastest move
    std::optional<Pose> target;
    bool allowed = true;
  };
  Preview move_preview_;
  QTimer* display_timer_ = nullptr;
  bool views_dirty_ = false;
  bool jog_at_boundary_ = false;
  /// "Stop and close": waiting for rest (at most kCloseStop_ms, then E-STOP).
  static constexpr qint64 kCloseStop_ms = 10000;
  bool closing_ = false;
  bool close_ready_ = false;
  QString offline_hint_;
  QElapsedTimer close_clock_;

  StateBar* state_bar_ = nullptr;
  WorkOffsetBar* work_offsets_ = nullptr;
  QTabWidget* main_tabs_ = nullptr;
  QTabWidget* control_tabs_ = nullptr;
  JogPanel* jog_panel_ = nullptr;
  MovePlanner* planner_ = nullptr;
  ProgramPanel* program_ = nullptr;
  StrategyPanel* strategy_ = nullptr;
  MechanismView* mechanism_ = nullptr;
  ForceGauges* gauges_ = nullptr;
  LivePlots* plots_ = nullptr;
  ComparisonView* comparison_view_ = nullptr;
  QPushButton* record_ = nullptr;
  QLabel* record_text_ = nullptr;
};

/// The plotted part of a telemetry sample, in an operator's units.
PlotSample plot_sample(const TelemetrySample& s);

}  // namespace archi::console
