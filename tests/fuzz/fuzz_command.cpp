// The core's first gate on every incoming command record (rtcore/core/command_check.hpp) takes
// any bytes the command ring holds: it must never crash, and what it lets through must be
// usable: every field the kind reads finite, every enum known, the reason named.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "archi/config/machine_config.hpp"
#include "archi/model/workspace.hpp"
#include "archi/protocol/command.hpp"
#include "command_check.hpp"

namespace {

bool finite(const archi::Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace archi;
  static const MachineConfig config{};
  static const CoreSettings settings{};
  // The ring slot as the core sees it: the bytes written, the rest of the slot zero.
  Command c;
  std::memset(&c, 0, sizeof c);
  std::memcpy(&c, data, size < sizeof c ? size : sizeof c);
  (void)command_checksum(c);
  (void)command_name(c.kind);
  MessageText why;
  const RejectReason reason = check_fields(c, config.machine, settings, why);
  require(reject_reason_name(reason) != "unknown");
  if (reason != RejectReason::none) {
    require(!why.view().empty());
    return 0;
  }
  require(command_name(c.kind) != "unknown");
  switch (c.kind) {
    case CommandKind::move:
      require(finite(c.pose) && std::isfinite(c.duration) && c.duration > 0.0);
      require(check_workspace(config.machine, from_wire(c.pose)).ok());
      break;
    case CommandKind::jog:
      require(finite(c.velocity) && c.lease > 0.0 && c.lease <= kMaxJogLease);
      break;
    case CommandKind::program_segment: {
      const Segment s = from_wire(c.segment);
      require(std::isfinite(s.duration) && s.duration > 0.0 && s.start.allFinite() &&
              s.end.allFinite());
      require(s.kind == SegmentKind::line || s.kind == SegmentKind::arc);
      break;
    }
    case CommandKind::feed_override:
      require(c.value >= 0.0 && c.value <= kMaxFeedOverride);
      break;
    case CommandKind::select_strategy:
      require(std::isfinite(c.value) && std::abs(c.value) <= config.machine.limits.drive_force);
      break;
    case CommandKind::set_gains:
      require(finite(c.kp) && finite(c.kd));
      break;
    case CommandKind::set_work_offset:
      require(finite(c.work_offset) && (valid_work_system(c.work_system) || c.work_system == 0));
      break;
    case CommandKind::select_work_offset:
      require(valid_work_system(c.work_system));
      break;
    case CommandKind::single_block:
      require(c.value == 0.0 || c.value == 1.0);
      break;
    default:
      break;
  }
  return 0;
}
