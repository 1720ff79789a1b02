#pragma once
// Recording telemetry to a CSV file, one row per control tick, for as long as the operator
// wants. Columns in the units an operator reads (mm, degrees, N).
#include <QFile>
#include <QString>
#include <QTextStream>
#include <cstdint>
#include <span>

#include "archi/protocol/telemetry.hpp"

namespace archi::console {

class TelemetryRecorder {
 public:
  /// Opens (truncates) `path` and writes the header. False with `error` set if it cannot.
  bool start(const QString& path, QString* error);
  void append(std::span<const TelemetrySample> samples);
  void stop();
  bool recording() const { return file_.isOpen(); }
  std::uint64_t rows() const { return rows_; }
  QString path() const { return file_.fileName(); }

  /// The header line (no newline), also what tests compare against.
  static QString header();
  /// One row (no newline).
  static QString row(const TelemetrySample& s);

 private:
  QFile file_;
  QTextStream out_;
  std::uint64_t rows_ = 0;
};

}  // namespace archi::console
