#pragma once
// A scripted sequence of steps for the console's unattended modes (--demo, --screenshot),
// its benchmark (archi-console-bench) and tests: each step runs an action once, then waits (event
// loop running) until its condition holds or its time runs out.
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <functional>
#include <vector>

namespace archi::console {

class Script : public QObject {
  Q_OBJECT
 public:
  explicit Script(QObject* parent = nullptr);

  /// Appends a step. `until` is polled every 20 ms after `action` ran.
  Script& then(QString name, std::function<void()> action, std::function<bool()> until,
               double timeout_s);
  /// A step that only waits `seconds`.
  Script& wait(QString name, double seconds);
  void start();
  /// Seconds since the current step began.
  double step_elapsed() const { return static_cast<double>(clock_.elapsed()) / 1000.0; }

 signals:
  void finished(bool ok, const QString& message);

 private:
  struct Step {
    QString name;
    std::function<void()> action;
    std::function<bool()> until;
    double timeout_s;
  };
  void poll();
  void enter(std::size_t index);

  std::vector<Step> steps_;
  std::size_t current_ = 0;
  QTimer timer_;
  QElapsedTimer clock_;
};

}  // namespace archi::console
