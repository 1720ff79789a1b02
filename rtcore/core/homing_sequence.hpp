#pragma once
// The homing sequence (docs/design.md "Real-time core"): all drives along −x until every home
// reference is found, settling, the positions set from the references, then the move to the
// safe pose. This keeps the step it is at, whether the positions are referenced (homed), where
// the search started and the line the status shows, and judges each tick of the search: every
// reference found, or none more within the travel allowed or before the workspace boundary.
// Core moves the machine (the jog, the controller, the move's plan check) and HomeReferences
// judges the inputs. Real-time: no allocation, no lock.
#include <cstdint>
#include <string_view>

#include "archi/protocol/status.hpp"
#include "fixed_text.hpp"
#include "home_references.hpp"

namespace archi {

class HomingSequence {
 public:
  /// The steps; their numbers are the status's `homing` field.
  enum class Step : std::uint8_t { idle = 0, seeking = 1, settling = 2, to_safe_pose = 3 };
  /// What a tick of the search found.
  enum class Seek : std::uint8_t { searching, found, failed };

  /// `homed`: positions need no homing (CoreSettings::start_homed); otherwise they are only
  /// assumed at the park pose until a homing.
  explicit HomingSequence(bool homed);

  /// home: not homed, the search starts with the nacelle at `x` (m), all drives toward −x at
  /// `speed` (m/s); `t` gets the line for the log and the reply.
  void start(double x, double speed, MessageText& t);
  /// One tick of the search, the nacelle at `x` (m), `found` every reference (`home` says which
  /// are): found, then settling; failed, back to idle with the drives still missing named,
  /// once it has gone `travel` (m) or the jog stopped at the workspace boundary
  /// (`at_boundary`); else still searching.
  Seek seek(bool found, double x, bool at_boundary, double travel, const HomeReferences& home);
  /// The positions are set from the references: homed.
  void referenced() { homed_ = true; }
  /// The move to the safe pose is asked for; `text`: what the status shows meanwhile.
  void to_safe_pose(std::string_view text);
  /// The sequence ends (done, failed or stopped), `text` saying how.
  void end(std::string_view text);
  /// Drive `drive`'s (0..3) encoder was lost: its count missed the motion meanwhile, so the
  /// positions are no longer referenced.
  void encoder_lost(int drive);

  Step step() const { return step_; }
  bool active() const { return step_ != Step::idle; }
  bool homed() const { return homed_; }
  std::string_view text() const { return text_of(text_); }

  /// The status's homing fields: homed, the step, the line.
  void fill_status(StatusSnapshot& st) const;

 private:
  Step step_ = Step::idle;
  bool homed_ = true;
  double start_x_ = 0.0;  ///< m: where the search started
  char text_[kTextCapacity] = {};
};

}  // namespace archi
