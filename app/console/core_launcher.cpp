#include "core_launcher.hpp"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>

namespace archi::console {

QString find_core_executable() {
  const QString name = "archi-rtcore";
  const QDir here(QCoreApplication::applicationDirPath());
  for (const QString& candidate :
       {here.filePath(name), here.filePath("../../rtcore/core/" + name)}) {
    const QFileInfo f(candidate);
    if (f.isFile() && f.isExecutable()) return f.canonicalFilePath();
  }
  return QStandardPaths::findExecutable(name);
}

QStringList core_unit_dirs() {
  const QByteArray given = qgetenv("ARCHI_CONSOLE_UNIT_DIRS");
  if (!given.isNull()) return QString::fromLocal8Bit(given).split(':', Qt::SkipEmptyParts);
  return {"/lib/systemd/system", "/usr/lib/systemd/system", "/etc/systemd/system"};
}

QString installed_core_unit() {
  for (const QString& dir : core_unit_dirs()) {
    const QFileInfo unit(QDir(dir).filePath("archi-rtcore.service"));
    if (unit.exists()) return unit.filePath();
  }
  return {};
}

CoreLauncher::~CoreLauncher() { stop(); }

bool CoreLauncher::start(const QString& executable, const QString& shm_name,
                         const QString& config_file, QString* error) {
  QStringList args{"--plant", "sim", "--shm-name", shm_name};
  if (!config_file.isEmpty()) args << "--config" << config_file;
  process_.setProcessChannelMode(QProcess::ForwardedChannels);
  process_.start(executable, args);
  if (!process_.waitForStarted(3000)) {
    if (error) *error = QString("cannot start %1: %2").arg(executable, process_.errorString());
    return false;
  }
  started_ = true;
  return true;
}

bool CoreLauncher::running() const { return started_ && process_.state() != QProcess::NotRunning; }

qint64 CoreLauncher::pid() const { return running() ? process_.processId() : 0; }

void CoreLauncher::stop(int grace_ms) {
  if (!running()) return;
  process_.terminate();
  if (!process_.waitForFinished(grace_ms)) {
    process_.kill();
    process_.waitForFinished(1000);
  }
}

}  // namespace archi::console
