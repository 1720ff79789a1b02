#include "script.hpp"

namespace archi::console {

Script::Script(QObject* parent) : QObject(parent) {
  timer_.setInterval(20);
  connect(&timer_, &QTimer::timeout, this, &Script::poll);
}

Script& Script::then(QString name, std::function<void()> action, std::function<bool()> until,
                     double timeout_s) {
  steps_.push_back({std::move(name), std::move(action), std::move(until), timeout_s});
  return *this;
}

Script& Script::wait(QString name, double seconds) {
  return then(
      std::move(name), {}, [this, seconds] { return step_elapsed() >= seconds; }, seconds + 1.0);
}

void Script::start() {
  if (steps_.empty()) {
    emit finished(true, "nothing to do");
    return;
  }
  enter(0);
  timer_.start();
}

void Script::enter(std::size_t index) {
  current_ = index;
  clock_.start();
  if (steps_[index].action) steps_[index].action();
}

void Script::poll() {
  if (current_ >= steps_.size()) return;
  const Step& s = steps_[current_];
  if (s.until && !s.until()) {
    if (step_elapsed() > s.timeout_s) {
      timer_.stop();
      current_ = steps_.size();
      emit finished(false,
                    QString("step '%1' did not complete within %2 s").arg(s.name).arg(s.timeout_s));
    }
    return;
  }
  if (current_ + 1 < steps_.size()) {
    enter(current_ + 1);
  } else {
    timer_.stop();
    current_ = steps_.size();
    emit finished(true, "done");
  }
}

}  // namespace archi::console
