#include "work_offset_keeper.hpp"

#include <cstring>

#include "command_check.hpp"

namespace archi {

namespace {

/// "G54".."G59", "G92" (work_system_name without allocating).
void work_system_text(MessageText& t, int system) {
  if (system == kG92Shift)
    t << "G92";
  else
    t << "G5" << (3 + system);
}

}  // namespace

WorkOffsetKeeper::WorkOffsetKeeper() { copy_text(text_, "not kept: this core has no state file"); }

void WorkOffsetKeeper::keep(const WorkOffsets& table, WorkOffsetStore* store,
                            std::string_view note) {
  table_ = table;
  store_ = store;
  copy_text(text_, note);
}

void WorkOffsetKeeper::change(const Command& c, MessageText& t) {
  work_system_text(t, c.work_system);
  if (c.kind == CommandKind::set_work_offset) {
    if (c.work_system == kG92Shift)
      table_.g92 = c.work_offset;
    else
      table_.system[static_cast<std::size_t>(c.work_system - 1)] = c.work_offset;
    t << " set to ";
    pose_text(t, from_wire(c.work_offset));
  } else {
    table_.active = c.work_system;
    t << " active";
  }
  if (store_) store_->publish(table_);
}

void WorkOffsetKeeper::fill_status(StatusSnapshot& st) const {
  st.work_offsets = table_;
  if (store_ && store_->failures() > 0)
    copy_text(st.work_offsets_text,
              "NOT SAVED: the state file could not be written (see the core's log); the offsets "
              "are lost when the core stops");
  else
    std::memcpy(st.work_offsets_text, text_, sizeof st.work_offsets_text);
}

}  // namespace archi
