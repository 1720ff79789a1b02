#include "run_progress.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

namespace archi {

RunProgress::RunProgress(const PlannedMotion& motion, std::vector<std::string> lines)
    : lines_(std::move(lines)) {
  starts_.reserve(motion.segments.size() + 1);
  for (const Segment& s : motion.segments) {
    starts_.push_back(total_s_);
    total_s_ += s.duration;
  }
  starts_.push_back(total_s_);
}

void RunProgress::advance(std::span<const TelemetrySample> samples, double period_s) {
  for (const TelemetrySample& s : samples)
    if (s.state == CoreState::moving || s.state == CoreState::stopping)
      program_s_ += s.feed * period_s;
}

void RunProgress::observe(const StatusSnapshot& status) {
  streams_ = streams_ || status.program_more;
  starved_ = status.program_starved;
  if (status.program_segment >= 0) queued_ = status.program_checked - status.program_segment;
  if (status.program_segment < 0 ||
      static_cast<std::size_t>(status.program_segment) + 1 >= starts_.size())
    return;
  segment_ = status.program_segment;
  line_ = status.program_line;
  const auto k = static_cast<std::size_t>(segment_);
  program_s_ = std::clamp(program_s_, starts_[k], starts_[k + 1]);
}

std::string RunProgress::line_text(int line, std::size_t width) const {
  if (line < 1 || static_cast<std::size_t>(line) > lines_.size()) return {};
  std::string text = lines_[static_cast<std::size_t>(line) - 1];
  const auto first = text.find_first_not_of(" \t");
  const auto last = text.find_last_not_of(" \t\r");
  text = first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  text.erase(std::unique(text.begin(), text.end(),
                         [](char a, char b) { return (a == ' ' || a == '\t') && a == b; }),
             text.end());  // the columns of aligned comments
  if (text.size() > width) text = text.substr(0, width - 3) + "...";
  return text;
}

std::string RunProgress::summary(double elapsed_s) const {
  const double percent = total_s_ > 0.0 ? 100.0 * program_s_ / total_s_ : 100.0;
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, "segment %d/%zu  %.1f %% of %.1f s  elapsed %.1f s",
                segment_ + 1, starts_.size() - 1, percent, total_s_, elapsed_s);
  std::string text = numbers;
  if (streams_) {
    std::snprintf(numbers, sizeof numbers, "  queue %d  held %u×", queued_, starved_);
    text += numbers;
  }
  if (line_ < 1) return text;
  return "line " + std::to_string(line_) + " [" + line_text(line_) + "]  " + text;
}

}  // namespace archi
