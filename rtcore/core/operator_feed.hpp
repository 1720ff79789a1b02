#pragma once
// The feed the operator asks for: the override (a fraction of the programmed feed, within
// what the running motion's plan check covered) and single block (a program pauses at the end
// of each block). The trajectory follows the granted feed; Core says when it changes.
// Real-time: no allocation, no lock.
#include <algorithm>

#include "archi/protocol/status.hpp"
#include "fixed_text.hpp"

namespace archi {

class OperatorFeed {
 public:
  /// The override asked for, within `feed_limit`, what the motion's check covered.
  [[nodiscard]] double granted(double feed_limit) const { return std::min(override_, feed_limit); }

  /// The override becomes `value`; `t` gets the reply ("feed override 150 %"), and when a
  /// motion is `following` it at most at `feed_limit`, below that, says so. Real-time.
  void set_override(double value, bool following, double feed_limit, MessageText& t);
  /// Single block on or off; `t` gets the reply. Real-time.
  void set_single_block(bool on, MessageText& t);

  double override_asked() const { return override_; }
  bool single_block() const { return single_block_; }

  /// The status's feed override and single block.
  void fill_status(StatusSnapshot& st) const;

 private:
  double override_ = 1.0;
  bool single_block_ = false;
};

}  // namespace archi
