#include "operator_feed.hpp"

namespace archi {

void OperatorFeed::set_override(double value, bool following, double feed_limit, MessageText& t) {
  override_ = value;
  t << "feed override ";
  t.fixed(value * 100.0, 0) << " %";
  if (following && granted(feed_limit) < override_) {
    t << ", this motion runs at most ";
    t.fixed(feed_limit * 100.0, 0) << " % (its plan check: drive limits)";
  }
}

void OperatorFeed::set_single_block(bool on, MessageText& t) {
  single_block_ = on;
  t << (on ? "single block: a program pauses at the end of each block (Resume runs the next)"
           : "single block off");
}

void OperatorFeed::fill_status(StatusSnapshot& st) const {
  st.feed_override = override_;
  st.single_block = single_block_;
}

}  // namespace archi
