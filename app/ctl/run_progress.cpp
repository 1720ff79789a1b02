#include "run_progress.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

namespace archi {

RunProgress::RunProgress(std::size_t segments, double total_s, ctl::ProgramText text)
    : segments_(segments), text_(std::move(text)), total_s_(total_s) {}

void RunProgress::sent(std::span<const Segment> segments) {
  if (!sent_.empty()) sent_.pop_back();  // the end of the last, now the start of the next
  for (const Segment& s : segments) {
    sent_.push_back({sent_s_, s.source_line});
    sent_s_ += s.duration;
  }
  sent_.push_back({sent_s_, -1});
}

int RunProgress::line_of_segment(std::size_t index) const {
  if (index < first_ || index + 1 >= first_ + sent_.size()) return -1;
  return sent_[index - first_].line;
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
  if (status.program_segment < 0) return;
  const auto k = static_cast<std::size_t>(status.program_segment);
  if (k < first_ || k + 1 >= first_ + sent_.size()) return;
  segment_ = status.program_segment;
  line_ = status.program_line;
  sent_.erase(sent_.begin(), sent_.begin() + static_cast<std::ptrdiff_t>(k - first_));
  first_ = k;
  program_s_ = std::clamp(program_s_, sent_[0].start_s, sent_[1].start_s);
}

std::string RunProgress::line_text(int line, std::size_t width) {
  std::string text = text_.line(line);
  const auto first = text.find_first_not_of(" \t");
  const auto last = text.find_last_not_of(" \t\r");
  text = first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  text.erase(std::unique(text.begin(), text.end(),
                         [](char a, char b) { return (a == ' ' || a == '\t') && a == b; }),
             text.end());  // the columns of aligned comments
  if (text.size() > width) text = text.substr(0, width - 3) + "...";
  return text;
}

std::string RunProgress::summary(double elapsed_s) {
  const double percent = total_s_ > 0.0 ? 100.0 * program_s_ / total_s_ : 100.0;
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, "segment %d/%zu  %.1f %% of %.1f s  elapsed %.1f s",
                segment_ + 1, segments_, percent, total_s_, elapsed_s);
  std::string text = numbers;
  if (streams_) {
    std::snprintf(numbers, sizeof numbers, "  queue %d  held %u×", queued_, starved_);
    text += numbers;
  }
  if (line_ < 1) return text;
  return "line " + std::to_string(line_) + " [" + line_text(line_) + "]  " + text;
}

}  // namespace archi
