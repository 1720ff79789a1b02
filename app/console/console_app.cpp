#include "console_app.hpp"

#include <unistd.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QPushButton>
#include <QScreen>
#include <QTextStream>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string_view>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/command.hpp"
#include "comparison_runner.hpp"
#include "core_launcher.hpp"
#include "live_plots.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "script.hpp"

namespace archi::console {
namespace {

void say(const QString& text) {
  std::fprintf(stderr, "archi-console: %s\n", text.toLocal8Bit().constData());
}

/// utime + stime of this process (s), from /proc/self/stat.
double process_cpu_seconds() {
  std::ifstream stat("/proc/self/stat");
  std::string all((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = all.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0.0;
  std::istringstream rest(all.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// Fills a history with `seconds` of 2 kHz-like data and measures full-window redraws.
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
  const double frame_data_s = 1.0 / 30.0;
  QElapsedTimer clock;
  clock.start();
  int frames = 0;
  while (clock.elapsed() < 4000) {
    feed(frame_data_s);
    plots.redraw();
    QCoreApplication::processEvents();
    ++frames;
  }
  const double fps = frames / (static_cast<double>(clock.elapsed()) / 1000.0);
  QTextStream(stdout)
      << QString(
             "replot: %1 frames/s with a full %2 s window (%3 samples per "
             "channel, 8 curves on 3 plots, %4 x %5 px, %6 points drawn per frame)\n")
             .arg(fps, 0, 'f', 1)
             .arg(LivePlots::kMaxWindow_s, 0, 'f', 0)
             .arg(plots.history().size())
             .arg(plots.width())
             .arg(plots.height())
             .arg(plots.points_drawn());
  return 0;
}

/// Steps that bring the machine to the paper's start pose, enabled and at rest.
void prepare_machine(Script& script, MainWindow& w, MachineLink& link) {
  auto state = [&link] { return link.status().state; };
  script
      .then(
          "connect to the core", {}, [&link] { return link.connected() && link.latest(); }, 15.0)
      .then(
          "reset a latched fault",
          [&link] {
            if (link.status().fault != FaultCode::none)
              link.send(Command::make(CommandKind::reset));
          },
          [&link] { return link.status().fault == FaultCode::none; }, 3.0)
      .then(
          "enable",
          [&link] {
            if (link.status().state == CoreState::disabled)
              link.send(Command::make(CommandKind::enable));
          },
          [state] { return state() == CoreState::enabled; }, 3.0)
      .then(
          "check the move to the paper's start",
          [&w] {
            w.show_control_tab(MainWindow::ControlTab::move);
            w.planner()->set_profile(Profile::quintic);
            w.planner()->set_duration(1.0);
            w.planner()->set_target(paper_move_start());
          },
          [&w] { return !w.planner()->checking(); }, 5.0)
      .then(
          "move to the paper's start",
          [&w] {
            if (w.planner()->plan()) w.planner()->go_button()->click();
          },
          [&link, state, &script] {
            return script.step_elapsed() > 0.1 && state() == CoreState::enabled &&
                   (from_wire(link.status().setpoint) - paper_move_start()).norm() < 1e-6;
          },
          5.0)
      .wait("settle", 0.3);
}

void paper_move(Script& script, MainWindow& w, MachineLink& link) {
  script
      .then(
          "check the paper's move",
          [&w] {
            w.planner()->set_profile(Profile::sine_ramp);
            w.planner()->set_duration(kPaperMoveDuration_s);
            w.planner()->set_target(paper_move_end());
          },
          [&w] { return !w.planner()->checking(); }, 5.0)
      .then(
          "run the paper's move", [&w] { w.planner()->go_button()->click(); },
          [&link, &script] {
            return script.step_elapsed() > 0.1 && link.status().state == CoreState::enabled &&
                   (from_wire(link.status().setpoint) - paper_move_end()).norm() < 1e-6;
          },
          5.0)
      .wait("settle", 0.6);
}

}  // namespace

std::optional<ConsoleOptions> parse_console_options(const QStringList& arguments, QString* error) {
  QCommandLineParser p;
  p.setApplicationDescription(
      "ARCHI operator console: jog, moves, programs, strategies, live plots.");
  p.addHelpOption();
  p.addVersionOption();
  const QCommandLineOption shm("shm-name", "Shared memory segment of the core.", "NAME", "archi");
  const QCommandLineOption start("start-core",
                                 "When no core runs, start one with the simulated plant, even "
                                 "where the core service is installed.");
  const QCommandLineOption no_start("no-start-core", "Only connect; never start a core.");
  const QCommandLineOption config("config", "Machine configuration (TOML).", "FILE");
  const QCommandLineOption program("program", "Load this G-code program at start.", "FILE");
  const QCommandLineOption screenshot("screenshot", "Write a PNG of the window, then exit.",
                                      "FILE");
  const QCommandLineOption demo("demo",
                                "Enable and run the paper's move first (with --screenshot).");
  const QCommandLineOption tab("tab", "Tab to show: machine or comparison (runs the comparison).",
                               "TAB", "machine");
  const QCommandLineOption bench("benchmark-replot",
                                 "Print the replot rate of a full 60 s window, then exit.");
  const QCommandLineOption cpu(
      "measure-cpu", "Follow moves for SECONDS, print the console's CPU use, exit.", "SECONDS");
  for (const auto* o : {&shm, &start, &no_start, &config, &program, &screenshot, &demo, &tab, &bench, &cpu})
    p.addOption(*o);
  if (!p.parse(arguments)) {
    *error = p.errorText() + "; see --help";
    return std::nullopt;
  }
  if (p.isSet("help") || p.isSet("version")) {
    if (p.isSet("help")) p.showHelp(0);
    p.showVersion();
  }
  ConsoleOptions o;
  o.shm_name = p.value(shm);
  if (p.isSet(start) && p.isSet(no_start)) {
    *error = "--start-core and --no-start-core contradict each other: give one";
    return std::nullopt;
  }
  o.start_core = p.isSet(start)      ? CoreStart::always
                 : p.isSet(no_start) ? CoreStart::never
                                     : CoreStart::automatic;
  o.config = p.value(config);
  o.program = p.value(program);
  o.screenshot = p.value(screenshot);
  o.demo = p.isSet(demo);
  o.tab = p.value(tab);
  o.benchmark_replot = p.isSet(bench);
  if (o.tab != "machine" && o.tab != "comparison") {
    *error = QString("--tab '%1': use machine or comparison").arg(o.tab);
    return std::nullopt;
  }
  if (p.isSet(cpu)) {
    bool ok = false;
    o.measure_cpu_s = p.value(cpu).toDouble(&ok);
    if (!ok || !(o.measure_cpu_s > 0.0)) {
      *error = QString("--measure-cpu '%1': give a number of seconds above 0").arg(p.value(cpu));
      return std::nullopt;
    }
  }
  if (o.shm_name.isEmpty() || o.shm_name.contains('/')) {
    *error = QString("--shm-name '%1': use a plain name without '/'").arg(o.shm_name);
    return std::nullopt;
  }
  return o;
}

QString find_config_file(const QString& given) {
  if (!given.isEmpty()) return given;
  const auto found =
      find_machine_config(QCoreApplication::applicationFilePath().toStdString());
  return found ? QString::fromStdString(found->string()) : QString();
}

bool should_start_core(CoreStart mode, QString* why_not) {
  switch (mode) {
    case CoreStart::always:
      return true;
    case CoreStart::never:
      *why_not = "waiting for a core (--no-start-core)";
      return false;
    case CoreStart::automatic:
      break;
  }
  const QString unit = installed_core_unit();
  if (unit.isEmpty()) return true;
  *why_not = QString("waiting for the core service (systemctl status archi-rtcore); it is "
                     "installed (%1), so the console starts no core of its own unless "
                     "given --start-core")
                 .arg(unit);
  return false;
}

int run_console(int argc, char** argv) {
  // --help and --version need no display (a packager's man page, an ssh session): answer
  // them before the GUI starts. QCommandLineParser prints and exits.
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help" || arg == "--help-all" || arg == "-v" || arg == "--version") {
      QCoreApplication app(argc, argv);
      QCoreApplication::setApplicationName("archi-console");
      QCoreApplication::setApplicationVersion(ARCHI_VERSION);
      QString error;
      parse_console_options(QCoreApplication::arguments(), &error);
      say(error);
      return 2;
    }
  }
  QApplication app(argc, argv);
  QApplication::setApplicationName("archi-console");
  QApplication::setApplicationVersion(ARCHI_VERSION);
  QString error;
  const auto options = parse_console_options(QApplication::arguments(), &error);
  if (!options) {
    say(error);
    return 2;
  }
  const QString config_file = find_config_file(options->config);
  MachineConfig config;
  try {
    if (!config_file.isEmpty()) config = load_machine_config(config_file.toStdString());
  } catch (const ConfigError& e) {
    say(QString::fromStdString(e.what()));
    return 2;
  }
  if (config_file.isEmpty()) say("no machine configuration found; using the compiled defaults");
  if (options->benchmark_replot) return benchmark_replot(config);

  CoreLauncher launcher;  // declared first: stopped last, after the link let go
  MachineLink link(options->shm_name);
  link.poll();
  QString waiting;
  if (!link.connected() && should_start_core(options->start_core, &waiting)) {
    const QString core = find_core_executable();
    if (core.isEmpty()) {
      say("no core runs on '" + options->shm_name +
          "' and archi-rtcore is neither next to the "
          "console nor on PATH: start a core, or pass --no-start-core to only wait for one");
    } else if (!launcher.start(core, options->shm_name, config_file, &error)) {
      say(error);
    } else {
      say(QString("started %1 --plant sim --shm-name %2 (pid %3)")
              .arg(core, options->shm_name)
              .arg(launcher.pid()));
    }
  }
  link.start();

  if (!waiting.isEmpty()) say(waiting);
  MainWindow window(config, link);
  window.set_offline_hint(waiting);
  window.resize(1600, 1000);
  window.show();
  if (!options->program.isEmpty()) {
    window.program_panel()->load_file(options->program);
    window.show_control_tab(MainWindow::ControlTab::program);
  }

  const bool scripted = !options->screenshot.isEmpty() || options->measure_cpu_s > 0.0;
  if (!scripted) return app.exec();

  int exit_code = 0;
  auto* script = new Script(&app);
  const bool comparison = options->tab == "comparison";
  if (options->demo || comparison || options->measure_cpu_s > 0.0) {
    window.plots()->set_window(5.0);
    prepare_machine(*script, window, link);
    paper_move(*script, window, link);
  } else {
    script
        ->then(
            "connect to the core", {}, [&link] { return link.connected(); }, 5.0)
        .wait("draw", 0.5);
  }
  if (comparison) {
    script
        ->then(
            "run the comparison", [&window] { window.run_comparison(); },
            [&window] { return !window.comparison_runner().running(); }, 60.0)
        .wait("draw", 0.5);
  } else if (options->demo) {
    script
        ->then(
            "preview the way back", [&window] { window.planner()->set_target(paper_move_start()); },
            {}, 1.0)
        .wait("draw", 0.3);
  }
  if (options->measure_cpu_s > 0.0) {
    auto cpu0 = std::make_shared<double>(0.0);
    auto received0 = std::make_shared<std::uint64_t>(0);
    auto redraws0 = std::make_shared<std::uint64_t>(0);
    auto wall = std::make_shared<QElapsedTimer>();
    auto forward = std::make_shared<bool>(false);
    auto since_send = std::make_shared<QElapsedTimer>();
    const double seconds = options->measure_cpu_s;
    script->then(
        "follow moves",
        [=, &window] {
          *cpu0 = process_cpu_seconds();
          *received0 = window.plots()->samples_received();
          *redraws0 = window.plots()->redraws();
          wall->start();
        },
        [=, &window, &link] {
          if (link.status().state == CoreState::enabled &&
              (!since_send->isValid() || since_send->elapsed() > 200)) {
            since_send->start();
            *forward = !*forward;
            link.send(Command::move(*forward ? paper_move_start() : paper_move_end(),
                                    kPaperMoveDuration_s, Profile::sine_ramp));
          }
          if (static_cast<double>(wall->elapsed()) < seconds * 1000.0) return false;
          const double elapsed = static_cast<double>(wall->elapsed()) / 1000.0;
          const double cpu = process_cpu_seconds() - *cpu0;
          QTextStream(stdout)
              << QString(
                     "console CPU while following moves: %1 % of one core (%2 s "
                     "user+system over %3 s); %4 telemetry samples/s plotted, "
                     "%5 redraws/s, %6 samples lost\n")
                     .arg(100.0 * cpu / elapsed, 0, 'f', 1)
                     .arg(cpu, 0, 'f', 2)
                     .arg(elapsed, 0, 'f', 1)
                     .arg(static_cast<double>(window.plots()->samples_received() - *received0) /
                              elapsed,
                          0, 'f', 0)
                     .arg(static_cast<double>(window.plots()->redraws() - *redraws0) / elapsed, 0,
                          'f', 1)
                     .arg(link.dropped());
          return true;
        },
        seconds + 10.0);
  }
  if (comparison)
    script
        ->then(
            "show the comparison", [&window] { window.show_comparison(true); }, {}, 1.0)
        .wait("draw", 0.3);
  QObject::connect(script, &Script::finished, &app, [&](bool ok, const QString& message) {
    if (!ok) {
      say("scripted run failed: " + message);
      exit_code = 1;
    }
    if (!options->screenshot.isEmpty()) {
      if (window.grab().save(options->screenshot, "PNG")) {
        say("wrote " + options->screenshot);
      } else {
        say("cannot write " + options->screenshot);
        exit_code = 1;
      }
    }
    QApplication::quit();
  });
  script->start();
  app.exec();
  return exit_code;
}

}  // namespace archi::console
