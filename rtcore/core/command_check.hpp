#pragma once
// The first gate of every command: are its fields numbers, known enum values, within their
// bounds, and a target inside the workspace? State and plan are checked after this.
#include "archi/model/machine.hpp"
#include "archi/model/workspace.hpp"
#include "archi/protocol/command.hpp"
#include "core_settings.hpp"
#include "fixed_text.hpp"

namespace archi {

/// none when the fields of `c` (those its kind uses) are valid; otherwise the reason, with
/// `why` saying which field and what would be right. Real-time.
RejectReason check_fields(const Command& c, const Machine& machine, const CoreSettings& settings,
                          MessageText& why);

/// Names the first workspace violation of `check` in `why` (without allocating). Real-time.
void describe_violation(const WorkspaceCheck& check, MessageText& why);

/// "(950.0 mm, -500.0 mm, 90.00 deg)": `x` in the units an operator reads. Real-time.
void pose_text(MessageText& t, const Pose& x);

}  // namespace archi
