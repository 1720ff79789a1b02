#pragma once
// One QApplication for the whole test program (gtest_main owns main()), created on first
// use so that listing the tests needs no display; and waiting on the event loop.
#include <QApplication>
#include <QElapsedTimer>
#include <QThread>

namespace archi::console::testing {

inline QApplication& qt_app() {
  static int argc = 1;
  static char name[] = "archi_console_tests";
  static char* argv[] = {name, nullptr};
  static auto* app = new QApplication(argc, argv);  // never destroyed: widgets may outlive tests
  return *app;
}

/// Runs the event loop until `condition` holds or `timeout_ms` passes; whether it held.
template <class Condition>
bool wait_until(Condition condition, int timeout_ms) {
  QElapsedTimer clock;
  clock.start();
  while (!condition()) {
    if (clock.elapsed() > timeout_ms) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    QThread::msleep(1);
  }
  return true;
}

/// Runs the event loop for `ms`.
inline void pump(int ms) {
  wait_until([] { return false; }, ms);
}

}  // namespace archi::console::testing
