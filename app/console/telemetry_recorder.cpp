#include "telemetry_recorder.hpp"

#include "qt_text.hpp"

namespace archi::console {

QString TelemetryRecorder::header() {
  return "tick,time_s,state,strategy,program_line,flags,"
         "desired_x_mm,desired_y_mm,desired_theta_deg,"
         "measured_x_mm,measured_y_mm,measured_theta_deg,"
         "error_x_mm,error_y_mm,error_theta_deg,"
         "q1_mm,q2_mm,q3_mm,q4_mm,F1_N,F2_N,F3_N,F4_N,"
         "wrench_x_N,wrench_y_N,wrench_z_Nm,internal_N,feed,wake_latency_us,compute_us";
}

QString TelemetryRecorder::row(const TelemetrySample& s) {
  QString r;
  r.reserve(300);
  auto num = [&r](double v, int decimals) {
    r += ',';
    r += QString::number(v, 'f', decimals);
  };
  r += QString::number(s.tick);
  num(s.time, 6);
  r += ',' + qt_text(state_name(s.state));
  r += ',' + qt_text(strategy_name(s.strategy));
  r += ',' + QString::number(s.program_line);
  r += ',' + QString::number(s.flags);
  for (const Vec3* p : {&s.desired, &s.measured, &s.error}) {
    num((*p)[0] * 1000.0, 4);
    num((*p)[1] * 1000.0, 4);
    num(degrees((*p)[2]), 5);
  }
  for (double q : s.drive_position) num(q * 1000.0, 4);
  for (double f : s.drive_force) num(f, 3);
  for (double w : s.wrench) num(w, 3);
  num(s.internal_force, 3);
  num(s.feed, 4);
  num(s.wake_latency_ns / 1000.0, 2);
  num(s.compute_ns / 1000.0, 2);
  return r;
}

bool TelemetryRecorder::start(const QString& path, QString* error) {
  stop();
  file_.setFileName(path);
  if (!file_.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
    if (error) *error = QString("cannot write %1: %2").arg(path, file_.errorString());
    return false;
  }
  out_.setDevice(&file_);
  out_ << header() << '\n';
  rows_ = 0;
  error_.clear();
  flush();
  return true;
}

bool TelemetryRecorder::append(std::span<const TelemetrySample> samples) {
  if (!recording()) return false;
  for (const TelemetrySample& s : samples) out_ << row(s) << '\n';
  rows_ += samples.size();
  if (since_flush_.elapsed() >= kFlush_ms) flush();
  if (out_.status() != QTextStream::Ok || file_.error() != QFileDevice::NoError) {
    error_ = QString("recording to %1 stopped after %2 rows: %3; free some space or record "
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
  out_.flush();  // QTextStream → QFile → write(2): in the kernel, safe from a crash of ours
  file_.flush();
  since_flush_.start();
}

void TelemetryRecorder::stop() {
  if (!recording()) return;
  flush();
  out_.setDevice(nullptr);
  file_.close();
}

}  // namespace archi::console
