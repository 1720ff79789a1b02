// The console's side of the safety issue, against a real archi-rtcore with the simulated
// plant: E-STOP reaches the core within 50 ms whatever the console is doing, closing the
// window during motion stops the machine or asks first, and a recording keeps every sample
// up to a core loss.
#include <QFile>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <QTextStream>
#include <QTimer>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "archi/protocol/command.hpp"
#include "console_widgets.hpp"
#include "core_under_test.hpp"
#include "jog_panel.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"
#include "state_bar.hpp"

namespace archi::console::testing {
namespace {

std::int64_t monotonic_ns() {  // CLOCK_MONOTONIC, the clock of TelemetrySample::time_ns
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr double kEstopBudget_ms = 50.0;

/// Notes the CLOCK_MONOTONIC time of the first telemetry sample that shows an e-stop
/// (stopping, or the e-stop fault), from every sample the console reads.
class StopSeen {
 public:
  explicit StopSeen(MachineLink& link) : link_(link) {
    connection_ = QObject::connect(&link, &MachineLink::telemetryArrived, [this] {
      for (const TelemetrySample& s : link_.last_batch()) {
        if (at_ns_ == 0 && (s.state == CoreState::stopping ||
                            (s.state == CoreState::fault && s.fault == FaultCode::estop)))
          at_ns_ = s.time_ns;
      }
    });
  }
  ~StopSeen() { QObject::disconnect(connection_); }
  std::int64_t at_ns() const { return at_ns_; }

 private:
  MachineLink& link_;
  QMetaObject::Connection connection_;
  std::int64_t at_ns_ = 0;
};

/// An operator's E-STOP arriving while the console is busy: another thread (as the window
/// system does) puts the key press (or the click on the button) in the GUI's event queue
/// as soon as `go` is raised. `before_press` runs on the GUI thread just before QTest
/// presses, to see what the console was doing then.
class OperatorPress {
 public:
  enum class How { escape, f1, button };
  OperatorPress(MainWindow& window, How how, std::function<void()> before_press)
      : window_(window), how_(how), before_press_(std::move(before_press)) {
    thread_ = std::thread([this] {
      const std::int64_t give_up = monotonic_ns() + 30'000'000'000;
      while (!go_.load() && monotonic_ns() < give_up) std::this_thread::yield();
      pressed_ns_ = monotonic_ns();
      QMetaObject::invokeMethod(
          &window_,
          [this] {
            if (before_press_) before_press_();
            switch (how_) {
              case How::escape:
                QTest::keyClick(&window_, Qt::Key_Escape);
                break;
              case How::f1:
                QTest::keyClick(&window_, Qt::Key_F1);
                break;
              case How::button:
                QTest::mouseClick(widget<StateBar>(window_, "stateBar")->estop_button(),
                                  Qt::LeftButton);
                break;
            }
            handled_ = true;
          },
          Qt::QueuedConnection);
    });
  }
  ~OperatorPress() {
    go_ = true;
    thread_.join();
  }
  /// The press happens now, whatever the GUI thread is about to do.
  void go() { go_ = true; }
  std::int64_t pressed_ns() const { return pressed_ns_; }
  bool handled() const { return handled_; }

 private:
  MainWindow& window_;
  How how_;
  std::function<void()> before_press_;
  std::atomic<bool> go_{false};
  std::atomic<std::int64_t> pressed_ns_{0};
  bool handled_ = false;
  std::thread thread_;
};

class Safety : public ConsoleOnCore {
 protected:
  /// Waits for the stop to show, then reports and checks the latency.
  void expect_estop_within_budget(const OperatorPress& press, const StopSeen& seen,
                                  const char* what) {
    ASSERT_TRUE(wait_until([&] { return press.handled() && seen.at_ns() != 0; }, 10000))
        << "no e-stop seen in telemetry; state " << state_name(status().state);
    const double ms = static_cast<double>(seen.at_ns() - press.pressed_ns()) / 1e6;
    std::printf(
        "[measured] E-STOP %s: %.1f ms from the press to the first telemetry sample "
        "showing the stop\n",
        what, ms);
    EXPECT_LE(ms, kEstopBudget_ms) << what;
    ASSERT_TRUE(wait_until([&] { return status().state == CoreState::fault; }, 3000));
    EXPECT_EQ(status().fault, FaultCode::estop);
    EXPECT_FALSE(status().drives_enabled);
  }

  /// A program of `segments` lines of 1 mm at `feed_mm_min`, back and forth.
  static QString long_program(int segments, int feed_mm_min) {
    QString text = "G21 G90 G61\nG0 X1150 Y-550 C0\n";  // G61: one segment per line
    for (int i = 0; i < segments; ++i)
      text += QString("G1 X%1 F%2\n").arg(i % 2 == 0 ? 1151 : 1150).arg(feed_mm_min);
    return text + "M2\n";
  }

  void click_go_when_checked() {
    MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
    ASSERT_TRUE(wait_until([&] { return planner->plan().has_value(); }, 20000))
        << planner->verdict().toStdString();
    ASSERT_TRUE(wait_until([&] { return planner->go_button()->isEnabled(); }, 2000));
    planner->go_button()->click();
  }
};

TEST_F(Safety, EstopKeyReachesTheCoreWhileItPlanChecksA600sMove) {
  enable();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::quintic);
  planner->set_duration(600.0);  // the core's plan check of it: about 1.5 s
  planner->set_target(kPaperMoveEnd);
  ASSERT_TRUE(wait_until([&] { return planner->plan().has_value(); }, 20000))
      << planner->verdict().toStdString();
  const auto accepted0 = status().commands_accepted;
  bool reply_pending = false;
  StopSeen seen(*link_);
  OperatorPress press(*window_, OperatorPress::How::escape,
                      [&] { reply_pending = status().commands_accepted == accepted0; });
  press.go();
  planner->go_button()->click();  // the move goes to the core, which checks 600 s of it
  expect_estop_within_budget(press, seen, "(Esc) while the core plan-checks a 600 s move");
  EXPECT_TRUE(reply_pending) << "the press came while the console waited for the core's check";
}

TEST_F(Safety, EstopButtonReachesTheCoreWhileItPlanChecksA600sMove) {
  enable();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::quintic);
  planner->set_duration(600.0);
  planner->set_target(kPaperMoveEnd);
  ASSERT_TRUE(wait_until([&] { return planner->plan().has_value(); }, 20000));
  StopSeen seen(*link_);
  OperatorPress press(*window_, OperatorPress::How::button, {});
  press.go();
  planner->go_button()->click();
  expect_estop_within_budget(press, seen, "(button) while the core plan-checks a 600 s move");
}

TEST_F(Safety, EstopKeyReachesTheCoreWhileALongProgramIsCommittedRecordByRecord) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  // The G0 to the start and these G1s fill the core (one command each: seconds of records).
  constexpr int kSegments = static_cast<int>(kProgramCapacity) - 1;
  ASSERT_TRUE(program->load_text(long_program(kSegments, 600), "long.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 20000))
      << program->error_text().toStdString();
  StopSeen seen(*link_);
  OperatorPress press(*window_, OperatorPress::How::escape, {});
  press.go();
  program->start_button()->click();  // begin, 2048 segments, commit: one reply each
  expect_estop_within_budget(press, seen, "(Esc) while a 2048-record program is committed");
  pump(200);
  EXPECT_NE(status().program, ProgramState::running) << "the program never starts";
  EXPECT_LT(status().program_segments, kSegments + 2) << "the load was abandoned";
}

TEST_F(Safety, EstopKeyReachesTheCoreWhileTheMovePlannerChecksA600sMove) {
  enable();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::quintic);
  planner->set_target(kPaperMoveEnd);
  bool still_checking = false;
  StopSeen seen(*link_);
  OperatorPress press(*window_, OperatorPress::How::escape,
                      [&] { still_checking = !planner->plan().has_value(); });
  press.go();
  planner->set_duration(600.0);  // the console's own check of 600 s of motion
  expect_estop_within_budget(press, seen, "(Esc) while the move planner checks a 600 s move");
  EXPECT_TRUE(still_checking) << "the press came while the planner was checking";
}

TEST_F(Safety, EstopF1ReachesTheCoreWhileTheProgramPanelChecksA600sProgram) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  const QString text = long_program(600, 60);  // 600 mm at 1 mm/s: 600 s of motion
  bool still_checking = false;
  StopSeen seen(*link_);
  OperatorPress press(*window_, OperatorPress::How::f1,
                      [&] { still_checking = !program->start_button()->isEnabled(); });
  press.go();
  program->load_text(text, "slow.ngc");
  expect_estop_within_budget(press, seen, "(F1) while the program panel checks a 600 s program");
  EXPECT_TRUE(still_checking) << "the press came while the program was being checked";
}

/// Answers the close dialog as an operator would, once it shows.
void answer_close_dialog(const QString& button, QString* text_seen) {
  QTimer::singleShot(0, [button, text_seen] {
    QTimer* t = new QTimer();
    QObject::connect(t, &QTimer::timeout, [t, button, text_seen] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (!box) return;
      *text_seen = box->text();
      for (QAbstractButton* b : box->buttons())
        if (b->text() == button) b->click();
      t->deleteLater();
    });
    t->start(10);
  });
}

TEST_F(Safety, ClosingDuringAMoveAsksAndStopAndCloseStopsAlongThePath) {
  enable();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::quintic);
  planner->set_duration(4.0);
  planner->set_target(kPaperMoveEnd);
  click_go_when_checked();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 3000));
  pump(300);
  QString asked;
  answer_close_dialog("Stop and close", &asked);
  window_->close();
  EXPECT_EQ(asked, "The machine is moving. Stop it and close?");
  ASSERT_TRUE(wait_until([&] { return !window_->isVisible(); }, 8000))
      << "closes once the machine is at rest";
  EXPECT_EQ(status().state, CoreState::enabled) << "stopped along the path and holding";
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  EXPECT_GT((from_wire(status().setpoint) - kPaperMoveEnd).head<2>().norm(), 0.05)
      << "stopped well before the target";
  const Pose held = from_wire(status().setpoint);
  pump(300);
  EXPECT_LT((from_wire(status().setpoint) - held).norm(), 1e-9) << "and stays there";
}

TEST_F(Safety, ClosingDuringAMoveAndCancellingKeepsTheConsoleWatching) {
  enable();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::quintic);
  planner->set_duration(2.0);
  planner->set_target(kPaperMoveEnd);
  click_go_when_checked();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 3000));
  QString asked;
  answer_close_dialog("Cancel", &asked);
  window_->close();
  EXPECT_FALSE(asked.isEmpty()) << "asked first";
  EXPECT_TRUE(window_->isVisible());
  ASSERT_TRUE(wait_at_rest(5000));
  EXPECT_EQ(status().fault, FaultCode::none);
  EXPECT_LT((from_wire(status().setpoint) - kPaperMoveEnd).norm(), 1e-6) << "the move ran on";
}

TEST_F(Safety, ClosingDuringAJogStopsTheJogThenCloses) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  QPushButton* plus_x = widget<JogPanel>(*window_, "jogPanel")->button(JogAxis::x, +1);
  ASSERT_TRUE(wait_until([&] { return plus_x->isEnabled(); }, 1000));
  QTest::mousePress(plus_x, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::jogging; }, 1000));
  QString asked;
  answer_close_dialog("Stop and close", &asked);
  window_->close();
  EXPECT_FALSE(asked.isEmpty()) << "asked first";
  ASSERT_TRUE(wait_until([&] { return !window_->isVisible(); }, 5000));
  EXPECT_EQ(status().state, CoreState::enabled);
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  QTest::mouseRelease(plus_x, Qt::LeftButton);
}

TEST_F(Safety, ClosingAtRestClosesAtOnce) {
  enable();
  window_->close();
  EXPECT_FALSE(window_->isVisible());
}

TEST_F(Safety, ARecordingKeepsEverySampleUpToACoreLoss) {
  QTemporaryDir dir;
  const QString path = dir.filePath("t.csv");
  std::uint64_t first_tick = 0, last_tick = 0;
  QObject::connect(link_.get(), &MachineLink::telemetryArrived, [&] {
    const auto batch = link_->last_batch();
    if (recording(*window_)) {
      if (first_tick == 0) first_tick = batch.front().tick;
      last_tick = batch.back().tick;
    }
  });
  QString error;
  ASSERT_TRUE(window_->start_recording(path, &error)) << error.toStdString();
  auto lines_on_disk = [&] {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) return std::int64_t{0};
    return static_cast<std::int64_t>(f.readAll().count('\n'));
  };
  ASSERT_TRUE(wait_until([&] { return recorded_rows(*window_) > 1000; }, 5000));
  const auto rows_then = static_cast<std::int64_t>(recorded_rows(*window_));
  EXPECT_TRUE(wait_until([&] { return lines_on_disk() - 1 >= rows_then; }, 1500))
      << "the rows reach the file within a second while recording";
  core_->kill_hard();  // SIGKILL mid-recording
  ASSERT_TRUE(wait_until([&] { return !link_->connected(); }, 2000));
  EXPECT_FALSE(recording(*window_)) << "the recording ends with the core";
  QFile file(path);
  ASSERT_TRUE(file.open(QIODevice::ReadOnly | QIODevice::Text));
  QTextStream in(&file);
  ASSERT_EQ(in.readLine(), TelemetryRecorder::header());
  std::uint64_t rows = 0, previous = 0, first = 0;
  while (!in.atEnd()) {
    const std::uint64_t tick = in.readLine().section(',', 0, 0).toULongLong();
    if (rows == 0) first = tick;
    if (rows > 0 && tick != previous + 1) ADD_FAILURE() << "gap after tick " << previous;
    previous = tick;
    ++rows;
  }
  std::printf("[measured] recording: %llu rows kept up to the core's SIGKILL (ticks %llu..%llu)\n",
              static_cast<unsigned long long>(rows), static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(previous));
  EXPECT_EQ(first, first_tick);
  EXPECT_EQ(previous, last_tick) << "every sample received up to the loss is in the file";
  EXPECT_EQ(rows, recorded_rows(*window_));
  bool said = false;
  for (QLabel* l : window_->findChildren<QLabel*>())
    if (l->text().contains("core lost: recording ended")) said = true;
  EXPECT_TRUE(said) << "the console says the recording ended with the core";
}

}  // namespace
}  // namespace archi::console::testing
