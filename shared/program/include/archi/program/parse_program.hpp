#pragma once
// Reading machining programs: the RS-274/NGC (LinuxCNC) subset that ARCHI understands.
//
//   G0            rapid move, straight line, at the planner's rapid speed
//   G1            straight feed move at F
//   G2 / G3       arc in XY, clockwise / counter-clockwise: centre I J relative to the start
//                 point (LinuxCNC's default G91.1), or radius R (R < 0: the arc over 180°);
//                 I J with end = start: a full circle
//   G4 P<s>       dwell, seconds
//   G17 G21 G94   accepted (XY plane, millimetres, feed per minute: the only modes)
//   G40 G49 G80   accepted, doing nothing: they cancel modes ARCHI does not have (cutter
//                 compensation, tool length offset, canned cycle), as a CAM prologue writes
//   G61           exact stop: every feed move ends at rest (modal)
//   G64 [P<mm>]   continuous path: feed moves blend into each other, corners within P mm of the
//                 programmed path (modal); without P the configured [motion] blend tolerance.
//                 Before either, the configured mode ([motion] path_mode, G64 by default)
//   G20           refused: inches are not supported
//   G90 / G91     absolute / incremental X, Y, C (modal)
//   G54 .. G59    work coordinate system for the following lines (modal; the core's table,
//                 protocol/work_offsets.hpp); before the first one, the system active in the core
//   G92 X Y C     shift the work coordinates so that the current point is X, Y, C (absolute
//                 whatever G90/G91; axes not named keep theirs), as LinuxCNC; G92.1 cancels it.
//                 Both last to the end of the program; the core's own G92 is where it starts
//   G10           refused: offsets are set with archi-ctl offset or the console's Touch off
//   X Y           millimetres;   C  nacelle angle θ in degrees, unlimited (G90 C720: two turns)
//   F             feed, modal: mm/min along the XY path, held wherever the limits allow (the
//                 planner's continuous_path.hpp); on a pure rotation (no XY motion) degrees per
//                 minute of C, the peak rate of the turn
//   N             optional line number, first on its line
//   T<n> M6       accepted before the first move (the tool the operator fitted; changes
//                 nothing); after it refused: ARCHI has no tool changer, one program per tool
//   M3 S<rpm>     spindle on (modal) for the following moves; S is modal, M3 needs one; M5 off.
//                 The core switches the spindle output with the segments (off at the program's
//                 end, at a stop and in a fault). M4 refused: the output turns one way only
//   M7 M8 M9      refused: no coolant output
//   Z             refused: the parallel part has no Z (post-process for a 2D machine)
//   M2 / M30      program end (required: a program without one is refused, so that a file cut
//                 short is never run as if it were whole)
//   ( ... ) ;     comments; '%' lines; blank lines; letters in either case; spaces between a
//                 letter and its number
//
// The motion mode is modal: a line with only X, Y or C continues the last G0..G3. Any value
// beyond ±1e6 in its unit (mm, °, mm/min, s) is refused as absurd.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>

#include "archi/program/block.hpp"
#include "archi/program/program_error.hpp"

namespace archi {

using ParsedProgram = ProgramResult<Program>;

/// Largest magnitude accepted for any number (mm, degrees, mm/min, seconds).
inline constexpr double kProgramValueLimit = 1.0e6;

/// A program read one line at a time, as parse_program reads it (the modal state carried from
/// line to line, the same checks): a file of any length without holding its blocks.
class ProgramReader {
 public:
  struct ModalState;  ///< what a line leaves to the next (motion, distance, feed, ...)

  ProgramReader();
  ~ProgramReader();
  ProgramReader(ProgramReader&&) noexcept;
  ProgramReader& operator=(ProgramReader&&) noexcept;

  /// The next line's block (its text without the newline): none for a comment or a blank
  /// line, or the line's error.
  ProgramResult<std::optional<Block>> read_line(std::string_view text);
  /// After the last line: what is wrong with the program as a whole (empty, moves nothing, no
  /// M2), on its last block; nullopt when it is whole.
  std::optional<ProgramError> finish() const;
  int line() const { return line_; }  ///< lines read

 private:
  std::unique_ptr<ModalState> modal_;
  int line_ = 0;
  int last_line_ = 0, last_column_ = 0;  ///< of the last block read
  bool moves_ = false;                   ///< a block read moves the machine
};

/// Parses a program; the first error stops it and names its line and column.
ParsedProgram parse_program(std::string_view text);

/// The same, asking `progress` with the line reached every few thousand lines (a long
/// program parsed in the background); false from it ends the parse with an error
/// "parsing cancelled" at that line.
ParsedProgram parse_program(std::string_view text, const std::function<bool(int line)>& progress);

/// Reads and parses a program file (.ngc); an unreadable file is an error on line 0.
ParsedProgram load_program(const std::filesystem::path& file);

}  // namespace archi
