#pragma once
// archi-ctl run: the text of a program's lines, read from its file when asked (the running
// line, a refusal's line), so that a program of any length is never held whole. The lines
// asked for while a program runs come in order: each is read on from the last.
#include <filesystem>
#include <fstream>
#include <string>

namespace archi::ctl {

class ProgramText {
 public:
  explicit ProgramText(std::filesystem::path file);

  /// Line `line` (1-based) as the file has it, empty where it has none.
  std::string line(int line);

 private:
  std::filesystem::path file_;
  std::ifstream in_;
  int next_ = 1;  ///< the line in_ reads next
  int last_ = 0;  ///< the line last read, in `text_`
  std::string text_;
};

}  // namespace archi::ctl
