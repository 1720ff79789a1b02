#include "console_app.hpp"

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <cstdio>
#include <string_view>

#include "archi/config/machine_config.hpp"
#include "archi/protocol/command.hpp"
#include "comparison_runner.hpp"
#include "comparison_view.hpp"
#include "core_launcher.hpp"
#include "demo_script.hpp"
#include "live_plots.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"
#include "mechanism_view.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "script.hpp"

namespace archi::console {
namespace {

void say(const QString& text) {
  std::fprintf(stderr, "archi-console: %s\n", text.toLocal8Bit().constData());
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
  const QCommandLineOption feed_planning(
      "feed-planning",
      "The Program tab's feed at start: programmed or time-optimal (default: the "
      "configuration's [motion] feed_planning).",
      "FEED");
  for (const auto* o :
       {&shm, &start, &no_start, &config, &program, &screenshot, &demo, &tab, &feed_planning})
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
  if (o.tab != "machine" && o.tab != "comparison") {
    *error = QString("--tab '%1': use machine or comparison").arg(o.tab);
    return std::nullopt;
  }
  o.feed_planning = p.value(feed_planning);
  if (!o.feed_planning.isEmpty() && o.feed_planning != "programmed" &&
      o.feed_planning != "time-optimal") {
    *error = QString("--feed-planning '%1': use programmed or time-optimal").arg(o.feed_planning);
    return std::nullopt;
  }
  if (o.shm_name.isEmpty() || o.shm_name.contains('/')) {
    *error = QString("--shm-name '%1': use a plain name without '/'").arg(o.shm_name);
    return std::nullopt;
  }
  return o;
}

QString find_config_file(const QString& given) {
  if (!given.isEmpty()) return given;
  const auto found = find_machine_config(QCoreApplication::applicationFilePath().toStdString());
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
  *why_not = QString(
                 "waiting for the core service (systemctl status archi-rtcore); it is "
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
    if (arg == "-h" || arg == "--help" || arg == "--help-all" || arg == "-v" ||
        arg == "--version") {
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
  if (!options->feed_planning.isEmpty())
    config.path.feed_planning = options->feed_planning == "time-optimal"
                                    ? FeedPlanning::time_optimal
                                    : FeedPlanning::programmed;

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

  const bool scripted = !options->screenshot.isEmpty();
  if (!scripted) return app.exec();

  int exit_code = 0;
  auto* script = new Script(&app);
  const bool comparison = options->tab == "comparison";
  if (options->demo || comparison) {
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
        // The "fastest cycle (s)" column: planned in the background since the view opened.
        .then(
            "plan the fastest cycles", {},
            [&window] { return window.comparison()->cycle_times().has_value(); }, 60.0)
        .wait("draw", 0.5);
  } else if (!options->program.isEmpty()) {
    // The loaded program's backplot, checked from where the machine is (with --demo: where
    // the paper's move ended).
    script
        ->then(
            "check the program",
            [&window] { window.show_control_tab(MainWindow::ControlTab::program); },
            [&window] {
              return !window.program_panel()->loading() && !window.program_panel()->checking() &&
                     window.mechanism()->program_segments() > 0;
            },
            30.0)
        .then(
            "fit the program", [&window] { window.mechanism()->fit_program(); }, {}, 1.0)
        .wait("draw", 0.3);
  } else if (options->demo) {
    script
        ->then(
            "preview the fastest way back",
            [&window] {
              window.planner()->set_fastest();
              window.planner()->set_target(kPaperMoveStart);
            },
            [&window] { return !window.planner()->checking(); }, 20.0)
        .wait("draw", 0.3);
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
