#pragma once
// Recording telemetry to a CSV file, one row per control tick, for as long as the operator
// wants, in the columns `archi-ctl record` writes (protocol/telemetry_csv.hpp). Rows stream to the
// file as they come (memory stays bounded: a text buffer of a few kB) and reach the file at least
// every kFlush_ms, so whatever happens to the core or the console, the file keeps every
// sample received up to then.
#include <QElapsedTimer>
#include <QFile>
#include <QString>
#include <cstdint>
#include <span>
#include <string>

#include "archi/protocol/telemetry.hpp"

namespace archi::console {

class TelemetryRecorder {
 public:
  /// Opens (truncates) `path` and writes the header. False with `error` set if it cannot.
  static constexpr qint64 kFlush_ms = 250;

  bool start(const QString& path, QString* error);
  /// Writes the rows; false (recording stopped, error() set) when the file cannot take them.
  bool append(std::span<const TelemetrySample> samples);
  /// Writes what is buffered to the file now.
  void flush();
  void stop();
  /// Why the last recording stopped on its own (a write error), empty otherwise.
  const QString& error() const { return error_; }
  bool recording() const { return file_.isOpen(); }
  std::uint64_t rows() const { return rows_; }
  QString path() const { return file_.fileName(); }

  /// The header line (no newline), also what tests compare against.
  static QString header();
  /// One row (no newline).
  static QString row(const TelemetrySample& s);

 private:
  QFile file_;
  std::string text_;  ///< rows not yet written to the file
  std::uint64_t rows_ = 0;
  QElapsedTimer since_flush_;
  QString error_;
};

}  // namespace archi::console
