#pragma once
// A loaded program as the console keeps it: its text and where each line starts, not its
// parsed blocks (264 B a line, 265 MB at 10⁶ lines). Whoever needs the blocks parses them line
// by line as it reads them (blocks_of), holding no more than the planner's window.
#include <QByteArray>
#include <QString>
#include <memory>
#include <string_view>
#include <vector>

#include "archi/program/program_source.hpp"

namespace archi::console {

/// A program's text and where each of its lines starts: built once (on any thread), shared
/// read-only between the view, the checks and whoever loaded it.
struct ProgramText {
  QByteArray utf8;
  std::vector<qsizetype> line_start;  ///< offset of each line in utf8; one entry per line

  /// Indexes the lines of `utf8` (LF or CRLF).
  static std::shared_ptr<const ProgramText> index(QByteArray utf8);
  int lines() const { return static_cast<int>(line_start.size()); }
  /// 1-based line `line`, without its line end.
  QString line(int line) const;
  std::string_view view() const {
    return {utf8.constData(), static_cast<std::size_t>(utf8.size())};
  }
};

/// The blocks of `text` parsed line by line as they are asked for (blocks_from_text); the
/// source keeps the text alive.
BlockSource blocks_of(std::shared_ptr<const ProgramText> text);

}  // namespace archi::console
