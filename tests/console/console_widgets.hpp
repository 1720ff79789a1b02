#pragma once
// How the console tests reach the window's parts: by their object names, as an operator's
// script or an accessibility tool would, not through accessors on MainWindow. A part that is
// not there (renamed, or of another type) fails the test with a message that names it.
//
// The names MainWindow gives its parts (main_window.cpp): stateBar, workOffsetBar,
// controlTabs, jogPanel, movePlanner, programPanel, strategyPanel, mechanismView,
// forceGauges, livePlots, recordTelemetry, recordText, mainTabs, comparisonView, and the
// non-widgets jogController and comparisonRunner. The panels name their own parts
// (e.g. programView, programQueue, timeOptimalFeed, driveLamps, resetView).
#include <QLabel>
#include <QObject>
#include <QPushButton>
#include <QRegularExpression>
#include <QString>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace archi::console::testing {

/// The child of `root` (at any depth) called `name`, of type `T` (a widget, or any QObject
/// such as the JogController). Throws when there is none: Google Test reports the exception,
/// naming the part, as the failure of the test that asked for it.
template <class T>
T* widget(const QObject& root, const char* name) {
  T* found = root.findChild<T*>(QString::fromLatin1(name));
  if (found == nullptr) {
    const QObject* any = root.findChild<QObject*>(QString::fromLatin1(name));
    throw std::runtime_error(std::string("the console has no ") + T::staticMetaObject.className() +
                             " named '" + name + "'" +
                             (any != nullptr ? std::string(" (there is a ") +
                                                   any->metaObject()->className() + " of that name)"
                                             : std::string()));
  }
  return found;
}

/// The telemetry recording, as the window shows it: the Record button is down while it records.
inline bool recording(const QObject& window) {
  return widget<QPushButton>(window, "recordTelemetry")->isChecked();
}

/// The rows recorded so far, as the label beside the Record button says ("recording: N rows",
/// "N rows written to …", "… the N rows received up to the loss …"); 0 before the first.
inline std::uint64_t recorded_rows(const QObject& window) {
  static const QRegularExpression rows(R"((\d+) rows)");
  const QRegularExpressionMatch m = rows.match(widget<QLabel>(window, "recordText")->text());
  return m.hasMatch() ? m.captured(1).toULongLong() : 0;
}

}  // namespace archi::console::testing
