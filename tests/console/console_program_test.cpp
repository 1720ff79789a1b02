// archi-console as a program: it starts a core with the simulated plant when none runs, and
// stops it again when it exits; its screenshot mode writes a picture of the window.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>
#include <fstream>
#include <string>

namespace {

void core_app() {
  static int argc = 1;
  static char name[] = "archi_console_program_tests";
  static char* argv[] = {name, nullptr};
  static QCoreApplication app(argc, argv);
}

QString unique_name(const char* what) {
  return QString("archi-console-%1-%2").arg(what).arg(QCoreApplication::applicationPid());
}

/// A core owns machine `name`: its abstract socket @archi-rtcore/NAME is bound.
bool core_running(const QString& name) {
  std::ifstream unix_sockets("/proc/net/unix");
  const std::string bound = " @archi-rtcore/" + name.toStdString();
  for (std::string line; std::getline(unix_sockets, line);)
    if (line.size() >= bound.size() &&
        line.compare(line.size() - bound.size(), bound.size(), bound) == 0)
      return true;
  return false;
}

/// A directory standing for the system's unit directories (ARCHI_CONSOLE_UNIT_DIRS): empty,
/// as on a laptop, or with an archi-rtcore.service, as on an installed machine.
struct UnitDirs {
  explicit UnitDirs(bool service_installed) {
    if (service_installed) {
      QFile unit(dir.filePath("archi-rtcore.service"));
      if (unit.open(QIODevice::WriteOnly)) unit.write("[Unit]\nDescription=ARCHI core\n");
    }
  }
  QTemporaryDir dir;
};

int run(const QStringList& args, QString* output, int timeout_ms = 60000,
        const UnitDirs* units = nullptr) {
  static const UnitDirs none(false);
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("ARCHI_CONSOLE_UNIT_DIRS", (units ? units : &none)->dir.path());
  p.setProcessEnvironment(env);
  p.setProcessChannelMode(QProcess::MergedChannels);
  p.start(ARCHI_CONSOLE, args);
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    p.waitForFinished();
    return -1;
  }
  *output = QString::fromLocal8Bit(p.readAll());
  return p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
}

TEST(ConsoleProgram, StartsItsOwnCoreAndStopsItOnExit) {
  core_app();
  QTemporaryDir dir;
  const QString name = unique_name("own-core");
  ASSERT_FALSE(core_running(name));
  const QString png = dir.filePath("main.png");
  QString output;
  const int code = run({"--shm-name", name, "--screenshot", png, "--demo"}, &output);
  EXPECT_EQ(code, 0) << output.toStdString();
  EXPECT_TRUE(output.contains("started")) << output.toStdString();
  EXPECT_TRUE(output.contains("--plant sim")) << output.toStdString();
  EXPECT_FALSE(output.contains("failed")) << output.toStdString();
  EXPECT_FALSE(core_running(name)) << "the core it started is still running";
  const QImage shot(png);
  ASSERT_FALSE(shot.isNull());
  EXPECT_GE(shot.width(), 1200);
  EXPECT_GE(shot.height(), 700);
}

TEST(ConsoleProgram, WithNoStartCoreItOnlyWaitsForOne) {
  core_app();
  QTemporaryDir dir;
  const QString name = unique_name("no-core");
  QString output;
  const int code =
      run({"--shm-name", name, "--no-start-core", "--screenshot", dir.filePath("x.png")}, &output);
  EXPECT_NE(code, 0) << "no core to connect to: the scripted run fails";
  EXPECT_FALSE(output.contains("started")) << output.toStdString();
  EXPECT_FALSE(core_running(name));
  EXPECT_TRUE(QFileInfo(dir.filePath("x.png")).isFile()) << "the window is still drawn, offline";
}

TEST(ConsoleProgram, WhereTheCoreServiceIsInstalledItStartsNoCoreAndSaysItWaits) {
  core_app();
  QTemporaryDir dir;
  const UnitDirs installed(true);
  const QString name = unique_name("service");
  const QString png = dir.filePath("waiting.png");
  QString output;
  const int code = run({"--shm-name", name, "--screenshot", png}, &output, 60000, &installed);
  EXPECT_NE(code, 0) << "no core answers: the scripted run fails";
  EXPECT_FALSE(output.contains("started")) << output.toStdString();
  EXPECT_TRUE(output.contains("waiting for the core service (systemctl status archi-rtcore)"))
      << output.toStdString();
  EXPECT_TRUE(output.contains("--start-core")) << "says how to start one anyway";
  EXPECT_FALSE(core_running(name)) << "the name stays free for the service";
  EXPECT_TRUE(QFileInfo(png).isFile()) << "the window is still drawn, waiting";
}

TEST(ConsoleProgram, WithStartCoreItStartsOneEvenWhereTheServiceIsInstalled) {
  core_app();
  QTemporaryDir dir;
  const UnitDirs installed(true);
  const QString name = unique_name("forced");
  QString output;
  const int code =
      run({"--shm-name", name, "--start-core", "--screenshot", dir.filePath("forced.png")}, &output,
          60000, &installed);
  EXPECT_EQ(code, 0) << output.toStdString();
  EXPECT_TRUE(output.contains("started")) << output.toStdString();
  EXPECT_FALSE(core_running(name));
}

TEST(ConsoleProgram, HelpShowsHowTheCoreIsStarted) {
  core_app();
  QString output;
  EXPECT_EQ(run({"--help"}, &output), 0);
  EXPECT_TRUE(output.contains("--start-core")) << output.toStdString();
  EXPECT_TRUE(output.contains("--no-start-core")) << output.toStdString();
  EXPECT_EQ(run({"--start-core", "--no-start-core"}, &output), 2);
  EXPECT_TRUE(output.contains("contradict")) << output.toStdString();
}

TEST(ConsoleProgram, ABadOptionSaysWhatIsWrong) {
  core_app();
  QString output;
  EXPECT_EQ(run({"--tab", "nonsense"}, &output), 2);
  EXPECT_TRUE(output.contains("--tab 'nonsense'")) << output.toStdString();
  // The display benchmarks left the shipped console for archi-console-bench (tests/bench).
  EXPECT_EQ(run({"--measure-cpu", "10"}, &output), 2);
  EXPECT_TRUE(output.contains("measure-cpu")) << output.toStdString();
}

}  // namespace
