#include "program_queue.hpp"

#include <algorithm>

namespace archi {

void ProgramQueue::begin() {
  count_ = 0;
  checked_ = 0;
  more_ = false;
  motion_ = 0.0;
  state_ = ProgramState::loading;
}

void ProgramQueue::append(const Segment& s) {
  motion_ += s.duration;
  slots_[static_cast<std::size_t>(count_) % kProgramCapacity] = s;
  ++count_;
}

void ProgramQueue::check_passed(double feed_limit, bool more, const MotionContext& context) {
  motion_ = 0.0;
  if (loading()) {
    state_ = ProgramState::ready;
    context_ = context;
    feed_limit_ = feed_limit;
  } else {
    feed_limit_ = std::min(feed_limit_, feed_limit);
  }
  checked_ = count_;
  more_ = more;
}

void ProgramQueue::drop_batch() {
  motion_ = 0.0;
  if (loading()) {
    state_ = ProgramState::empty;
    count_ = 0;
    checked_ = 0;
  } else {
    count_ = checked_;
  }
}

bool ProgramQueue::unload_unstarted() {
  if (state_ != ProgramState::loading && state_ != ProgramState::ready) return false;
  state_ = ProgramState::empty;
  count_ = checked_ = 0;
  more_ = false;
  motion_ = 0.0;
  return true;
}

void ProgramQueue::start() {
  starved_ = 0;
  state_ = ProgramState::running;
}

void ProgramQueue::pause() { state_ = ProgramState::paused; }

void ProgramQueue::resume() { state_ = ProgramState::running; }

bool ProgramQueue::run_ended() {
  if (!under_way()) return false;
  const bool whole = count_ <= kCapacity && !more_ && checked_ == count_;
  state_ = whole ? ProgramState::ready : ProgramState::empty;
  if (whole) return false;
  count_ = checked_ = 0;
  more_ = false;
  return true;
}

int ProgramQueue::oldest_kept(std::optional<int> followed, std::optional<int> checking_from) const {
  int oldest = under_way() && followed ? *followed : 0;
  if (checking_from) oldest = std::min(oldest, *checking_from);
  return oldest;
}

void ProgramQueue::fill_status(StatusSnapshot& st) const {
  st.program = state_;
  st.program_segments = count_;
  st.program_more = more_;
  st.program_checked = checked_;
  st.program_starved = starved_;
  st.program_capacity = kCapacity;
}

PlanRequest ProgramQueue::commit_request(std::uint32_t sequence, bool more) const {
  PlanRequest r;
  r.sequence = sequence;
  r.kind = CommandKind::program_commit;
  r.segments = window();
  r.open_end = more;
  if (loading()) {
    r.first = 0;
    r.count = count_;
    r.feed_limit = kMaxFeedOverride;
  } else {
    r.first = checked_ - 1;
    r.count = count_ - r.first;
    r.start_time = r.segments[r.first].duration;
    r.feed_limit = feed_limit_;
  }
  return r;
}

}  // namespace archi
