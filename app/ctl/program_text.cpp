#include "program_text.hpp"

#include <utility>

namespace archi::ctl {

ProgramText::ProgramText(std::filesystem::path file) : file_(std::move(file)), in_(file_) {}

std::string ProgramText::line(int line) {
  if (line < 1) return {};
  if (line == last_) return text_;
  if (line < next_) {  // back to the start
    in_.close();
    in_.clear();
    in_.open(file_);
    next_ = 1;
  }
  for (; next_ <= line; ++next_)
    if (!std::getline(in_, text_)) return {};
  last_ = line;
  return text_;
}

}  // namespace archi::ctl
