// archi-console as a program: it starts a core with the simulated plant when none runs, and
// stops it again when it exits; its screenshot mode writes a picture of the window.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>
#include <filesystem>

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

bool segment_exists(const QString& name) {
  return std::filesystem::exists("/dev/shm/" + name.toStdString());
}

int run(const QStringList& args, QString* output, int timeout_ms = 60000) {
  QProcess p;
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
  ASSERT_FALSE(segment_exists(name));
  const QString png = dir.filePath("main.png");
  QString output;
  const int code = run({"--shm-name", name, "--screenshot", png, "--demo"}, &output);
  EXPECT_EQ(code, 0) << output.toStdString();
  EXPECT_TRUE(output.contains("started")) << output.toStdString();
  EXPECT_TRUE(output.contains("--plant sim")) << output.toStdString();
  EXPECT_FALSE(output.contains("failed")) << output.toStdString();
  EXPECT_FALSE(segment_exists(name)) << "the core it started is gone, with its segment";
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
  EXPECT_FALSE(segment_exists(name));
  EXPECT_TRUE(QFileInfo(dir.filePath("x.png")).isFile()) << "the window is still drawn, offline";
}

TEST(ConsoleProgram, ABadOptionSaysWhatIsWrong) {
  core_app();
  QString output;
  EXPECT_EQ(run({"--tab", "nonsense"}, &output), 2);
  EXPECT_TRUE(output.contains("--tab 'nonsense'")) << output.toStdString();
  EXPECT_EQ(run({"--measure-cpu", "-3"}, &output), 2);
  EXPECT_TRUE(output.contains("--measure-cpu")) << output.toStdString();
}

}  // namespace
