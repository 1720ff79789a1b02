#pragma once
// The work offsets the core keeps (G54..G59, G92, the active system): the table, changed by
// set_work_offset and select_work_offset, handed to the store that writes it across restarts
// (work_offset_store.hpp; none: held until exit), and what the status says about where it is
// kept. Core unloads a program planned with the old table. Real-time after keep(): no
// allocation, no lock.
#include <string_view>

#include "archi/protocol/command.hpp"
#include "archi/protocol/status.hpp"
#include "archi/protocol/work_offsets.hpp"
#include "fixed_text.hpp"
#include "work_offset_store.hpp"

namespace archi {

class WorkOffsetKeeper {
 public:
  WorkOffsetKeeper();

  /// The table to start with, where changes are kept (nullptr: nowhere) and the status line
  /// about it. Not real-time.
  void keep(const WorkOffsets& table, WorkOffsetStore* store, std::string_view note);
  /// A set_work_offset or select_work_offset the gate admitted: the table changes and goes to
  /// the store; `t` gets the line ("G55 set to (...)", "G92 active"). Real-time.
  void change(const Command& c, MessageText& t);

  const WorkOffsets& table() const { return table_; }

  /// The status's table and its line: "NOT SAVED ..." once a write to the store has failed.
  void fill_status(StatusSnapshot& st) const;

 private:
  WorkOffsets table_{};
  WorkOffsetStore* store_ = nullptr;
  char text_[kTextCapacity] = {};
};

}  // namespace archi
