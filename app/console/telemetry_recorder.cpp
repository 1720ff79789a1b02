#include "telemetry_recorder.hpp"

#include "archi/protocol/telemetry_csv.hpp"
#include "qt_text.hpp"

namespace archi::console {

QString TelemetryRecorder::header() { return qt_text(telemetry_csv_header()); }

QString TelemetryRecorder::row(const TelemetrySample& s) {
  std::string line;
  append_telemetry_csv_row(line, s);
  line.pop_back();  // the newline
  return qt_text(line);
}

bool TelemetryRecorder::start(const QString& path, QString* error) {
  stop();
  file_.setFileName(path);
  if (!file_.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
    if (error) *error = QString("cannot write %1: %2").arg(path, file_.errorString());
    return false;
  }
  text_ = telemetry_csv_header() + '\n';
  rows_ = 0;
  error_.clear();
  flush();
  return true;
}

bool TelemetryRecorder::append(std::span<const TelemetrySample> samples) {
  if (!recording()) return false;
  for (const TelemetrySample& s : samples) append_telemetry_csv_row(text_, s);
  rows_ += samples.size();
  if (since_flush_.elapsed() >= kFlush_ms) flush();
  if (file_.error() != QFileDevice::NoError) {
    error_ = QString(
                 "recording to %1 stopped after %2 rows: %3; free some space or record "
                 "elsewhere")
                 .arg(file_.fileName())
                 .arg(rows_)
                 .arg(file_.errorString());
    stop();
    return false;
  }
  return true;
}

void TelemetryRecorder::flush() {
  if (!recording()) return;
  // The rows → QFile → write(2): in the kernel, safe from a crash of ours.
  if (!text_.empty() && file_.write(text_.data(), static_cast<qint64>(text_.size())) >= 0) {
    text_.clear();
  }
  file_.flush();
  since_flush_.start();
}

void TelemetryRecorder::stop() {
  if (!recording()) return;
  flush();
  text_.clear();
  file_.close();
}

}  // namespace archi::console
