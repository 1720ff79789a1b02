// archi-console-bench: the console's display cost, outside the shipped console.
//
//   archi-console-bench --replot              full 60 s window redrawn as fast as it goes
//   archi-console-bench --follow-moves S      the whole window following the paper's move
//                                             back and forth for S seconds, on a core of its
//                                             own (simulated plant); prints, at the end, the
//                                             telemetry samples plotted, frames drawn, lost
//
// The CPU figure is measured from outside the process: tests/bench/console_cpu.sh runs
// --follow-moves and reads its /proc/PID/stat. Timings go to stdout, never into an assert.
#include <unistd.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QTextStream>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/command.hpp"
#include "console_app.hpp"
#include "core_launcher.hpp"
#include "demo_script.hpp"
#include "live_plots.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"
#include "move_planner.hpp"
#include "script.hpp"

namespace archi::console {
namespace {

/// Counts paint events per widget class (--count-paints): which widgets redraw how often.
class PaintCounter : public QObject {
 public:
  bool eventFilter(QObject* o, QEvent* e) override {
    const bool layout = e->type() == QEvent::LayoutRequest || e->type() == QEvent::Resize ||
                        e->type() == QEvent::Move;
    if (e->type() == QEvent::Paint || layout) {
      auto* w = qobject_cast<QWidget*>(o);
      const QString key =
          QString("%1%2 %3").arg(layout ? QString("[ev %1] ").arg(int(e->type())) : QString(),
                                 o->metaObject()->className(), o->objectName());
      auto& c = counts[key];
      ++c.first;
      if (w) c.second += static_cast<double>(w->width()) * w->height();
    }
    return false;
  }
  std::map<QString, std::pair<long, double>> counts;
};

/// Fills a history with a full window of 2 kHz-like data and measures full-window redraws.
int benchmark_replot(const MachineConfig& config) {
  LivePlots plots(config.machine.limits.drive_force, config.control.period);
  plots.resize(1200, 620);
  plots.set_window(LivePlots::kMaxWindow_s);
  plots.show();
  const double dt = config.control.period;
  long tick = 0;
  auto feed = [&](double seconds) {
    const long n = std::lround(seconds / dt);
    for (long i = 0; i < n; ++i, ++tick) {
      const double t = static_cast<double>(tick) * dt;
      PlotSample s;
      s.time_s = t;
      for (int d = 0; d < 4; ++d)
        s.force_N[d] =
            140.0 * std::sin(2.0 * kPi * 0.7 * t + d) + 8.0 * std::sin(2.0 * kPi * 97.0 * t + d);
      s.error_x_mm = 0.8 * std::sin(2.0 * kPi * 1.3 * t) + 0.05 * std::sin(2.0 * kPi * 211.0 * t);
      s.error_y_mm = 0.6 * std::cos(2.0 * kPi * 1.1 * t);
      s.error_theta_deg = 0.1 * std::sin(2.0 * kPi * 0.9 * t);
      s.internal_N = 30.0 * std::sin(2.0 * kPi * 0.3 * t);
      plots.append(s);
    }
  };
  feed(LivePlots::kMaxWindow_s);
  for (int i = 0; i < 5; ++i) {  // warm-up: fonts, layouts, backing stores
    plots.redraw();
    QCoreApplication::processEvents();
  }
  QElapsedTimer clock;
  clock.start();
  int frames = 0;
  while (clock.elapsed() < 4000) {
    feed(1.0 / 30.0);
    plots.redraw();
    QCoreApplication::processEvents();
    ++frames;
  }
  const double fps = frames / (static_cast<double>(clock.elapsed()) / 1000.0);
  QTextStream(stdout) << QString(
                             "replot: %1 frames/s with a full %2 s window (%3 samples per "
                             "channel, 8 curves on 3 plots, %4 x %5 px, %6 points drawn per "
                             "frame)\n")
                             .arg(fps, 0, 'f', 1)
                             .arg(LivePlots::kMaxWindow_s, 0, 'f', 0)
                             .arg(plots.history().size())
                             .arg(plots.width())
                             .arg(plots.height())
                             .arg(plots.points_drawn());
  return 0;
}

/// The console's window following moves on a core of its own for `seconds`.
int follow_moves(const MachineConfig& config, const QString& config_file, double seconds,
                 bool count_paints) {
  PaintCounter paint_counter;
  PaintCounter* paints = &paint_counter;
  CoreLauncher launcher;
  const QString shm = QString("archi-bench-%1").arg(getpid());
  QString error;
  const QString core = find_core_executable();
  if (core.isEmpty() || !launcher.start(core, shm, config_file, &error)) {
    std::fprintf(stderr, "archi-console-bench: cannot start archi-rtcore: %s\n",
                 core.isEmpty() ? "not found next to the bench or on PATH"
                                : error.toLocal8Bit().constData());
    return 1;
  }
  MachineLink link(shm);
  link.start();
  MainWindow window(config, link);
  window.resize(1600, 1000);
  window.show();
  window.plots()->set_window(5.0);

  int exit_code = 0;
  Script script;
  prepare_machine(script, window, link);
  paper_move(script, window, link);
  auto received0 = std::make_shared<std::uint64_t>(0);
  auto redraws0 = std::make_shared<std::uint64_t>(0);
  auto wall = std::make_shared<QElapsedTimer>();
  auto forward = std::make_shared<bool>(false);
  auto since_send = std::make_shared<QElapsedTimer>();
  script.then(
      "follow moves",
      [=, &window] {
        *received0 = window.plots()->samples_received();
        *redraws0 = window.plots()->redraws();
        wall->start();
        if (count_paints) qApp->installEventFilter(paints);
        QTextStream(stdout) << "following moves\n";
      },
      [=, &window, &link] {
        if (link.status().state == CoreState::enabled &&
            (!since_send->isValid() || since_send->elapsed() > 200)) {
          since_send->start();
          *forward = !*forward;
          link.send(Command::move(*forward ? kPaperMoveStart : kPaperMoveEnd, kPaperMoveDuration,
                                  Profile::sine_ramp));
        }
        if (static_cast<double>(wall->elapsed()) < seconds * 1000.0) return false;
        const double elapsed = static_cast<double>(wall->elapsed()) / 1000.0;
        QTextStream(stdout)
            << QString(
                   "followed moves %1 s: %2 telemetry samples/s plotted, %3 plot frames/s, "
                   "%4 samples lost\n")
                   .arg(elapsed, 0, 'f', 1)
                   .arg(static_cast<double>(window.plots()->samples_received() - *received0) /
                            elapsed,
                        0, 'f', 0)
                   .arg(static_cast<double>(window.plots()->redraws() - *redraws0) / elapsed, 0,
                        'f', 1)
                   .arg(link.dropped());
        for (const auto& [name, c] : paints->counts)
          if (static_cast<double>(c.first) > elapsed)
            QTextStream(stdout) << QString("paints/s %1 Mpx/s %2  %3\n")
                                       .arg(static_cast<double>(c.first) / elapsed, 6, 'f', 1)
                                       .arg(c.second / elapsed / 1e6, 6, 'f', 2)
                                       .arg(name);
        return true;
      },
      seconds + 10.0);
  // At rest before quitting: closing the window while it moves would ask the operator.
  script.then(
      "come to rest", {}, [&window] { return !window.machine_in_motion(); }, 10.0);
  QObject::connect(&script, &Script::finished, qApp, [&](bool ok, const QString& message) {
    if (!ok) {
      std::fprintf(stderr, "archi-console-bench: %s\n", message.toLocal8Bit().constData());
      exit_code = 1;
    }
    QApplication::quit();
  });
  script.start();
  QApplication::exec();
  return exit_code;
}

}  // namespace
}  // namespace archi::console

int main(int argc, char** argv) {
  using namespace archi::console;
  QApplication app(argc, argv);
  QCommandLineParser p;
  p.setApplicationDescription("The console's display cost (see tests/bench/console_cpu.sh).");
  p.addHelpOption();
  const QCommandLineOption replot("replot", "Replot rate of a full 60 s window.");
  const QCommandLineOption follow("follow-moves", "Follow moves for SECONDS.", "SECONDS");
  const QCommandLineOption config("config", "Machine configuration (TOML).", "FILE");
  const QCommandLineOption count("count-paints",
                                 "With --follow-moves: paint events per widget class and second.");
  p.addOptions({replot, follow, config, count});
  p.process(app);
  const QString config_file = find_config_file(p.value(config));
  archi::MachineConfig machine;
  try {
    if (!config_file.isEmpty()) machine = archi::load_machine_config(config_file.toStdString());
  } catch (const archi::ConfigError& e) {
    std::fprintf(stderr, "archi-console-bench: %s\n", e.what());
    return 2;
  }
  if (p.isSet(replot)) return benchmark_replot(machine);
  if (p.isSet(follow)) {
    bool ok = false;
    const double seconds = p.value(follow).toDouble(&ok);
    if (!ok || !(seconds > 0.0)) {
      std::fprintf(stderr, "archi-console-bench: --follow-moves: give seconds above 0\n");
      return 2;
    }
    return follow_moves(machine, config_file, seconds, p.isSet(count));
  }
  p.showHelp(2);
}
