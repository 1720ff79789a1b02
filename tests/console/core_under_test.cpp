#include "core_under_test.hpp"
#include "console_widgets.hpp"

#include <QCoreApplication>
#include <QPushButton>
#include <atomic>

#include "archi/protocol/wire.hpp"
#include "qt_test_app.hpp"
#include "state_bar.hpp"

namespace archi::console::testing {

CoreUnderTest::CoreUnderTest(const QString& plant, const QString& config) {
  static std::atomic<int> count{0};
  name_ = QString("archi-console-test-%1-%2").arg(QCoreApplication::applicationPid()).arg(++count);
  process_.setProcessChannelMode(QProcess::ForwardedErrorChannel);
  process_.setStandardOutputFile(QProcess::nullDevice());
  process_.start(ARCHI_RTCORE, {"--plant", plant, "--shm-name", name_, "--config", config,
                                "--state-dir", state_dir_.path()});
  if (!process_.waitForStarted(5000))
    ADD_FAILURE() << "cannot start " << ARCHI_RTCORE << ": "
                  << process_.errorString().toStdString();
}

CoreUnderTest::~CoreUnderTest() {
  if (process_.state() == QProcess::NotRunning) return;
  process_.terminate();
  if (!process_.waitForFinished(3000)) {
    process_.kill();
    process_.waitForFinished(2000);
  }
}

void CoreUnderTest::kill_hard() {
  process_.kill();
  process_.waitForFinished(2000);
}

void ConsoleOnCore::SetUp() {
  qt_app();
  config_ = load_machine_config(config_file_.toStdString());
  core_ = std::make_unique<CoreUnderTest>("sim", config_file_);
  link_ = std::make_unique<MachineLink>(core_->shm_name());
  link_->start(20);
  window_ = std::make_unique<MainWindow>(config_, *link_);
  window_->resize(1400, 900);
  window_->show();
  ASSERT_TRUE(wait_until([&] { return link_->connected() && link_->latest().has_value(); }, 8000))
      << "no connection to the core: " << link_->down_reason().toStdString();
}

void ConsoleOnCore::TearDown() {
  window_.reset();
  link_.reset();
  core_.reset();
}

void ConsoleOnCore::enable() {
  StateBar* const bar = widget<StateBar>(*window_, "stateBar");
  ASSERT_TRUE(wait_until([&] { return bar->enable_button()->isEnabled(); }, 2000));
  bar->enable_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::enabled; }, 2000))
      << "state " << state_name(status().state);
}

bool ConsoleOnCore::wait_at_rest(int timeout_ms) {
  return wait_until([&] { return status().state == CoreState::enabled; }, timeout_ms);
}

Pose ConsoleOnCore::measured() const { return from_wire(link_->latest()->measured); }
Pose ConsoleOnCore::setpoint() const { return from_wire(link_->latest()->desired); }

}  // namespace archi::console::testing
