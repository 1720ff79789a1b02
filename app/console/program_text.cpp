#include "program_text.hpp"

#include <cstring>
#include <utility>

namespace archi::console {

std::shared_ptr<const ProgramText> ProgramText::index(QByteArray utf8) {
  auto t = std::make_shared<ProgramText>();
  t->utf8 = std::move(utf8);
  const char* data = t->utf8.constData();
  const qsizetype size = t->utf8.size();
  t->line_start.reserve(static_cast<std::size_t>(size / 16 + 1));
  qsizetype at = 0;
  t->line_start.push_back(0);
  while (at < size) {
    const void* nl = std::memchr(data + at, '\n', static_cast<std::size_t>(size - at));
    if (!nl) break;
    at = static_cast<const char*>(nl) - data + 1;
    if (at < size) t->line_start.push_back(at);
  }
  if (size == 0) t->line_start.clear();
  return t;
}

QString ProgramText::line(int line) const {
  if (line < 1 || line > lines()) return {};
  const auto i = static_cast<std::size_t>(line - 1);
  const qsizetype begin = line_start[i];
  qsizetype end = i + 1 < line_start.size() ? line_start[i + 1] : utf8.size();
  while (end > begin && (utf8[end - 1] == '\n' || utf8[end - 1] == '\r')) --end;
  return QString::fromUtf8(utf8.constData() + begin, end - begin);
}

BlockSource blocks_of(std::shared_ptr<const ProgramText> text) {
  return [text, blocks = blocks_from_text(text->view())] { return blocks(); };
}

}  // namespace archi::console
