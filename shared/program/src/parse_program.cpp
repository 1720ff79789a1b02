#include "archi/program/parse_program.hpp"

#include <cmath>
#include <memory>
#include <string>

#include "line_words.hpp"

namespace archi {
namespace {

using program_detail::LineWords;
using program_detail::RawWord;

constexpr std::string_view kGCodes =
    "G0, G1, G2, G3, G4, G17, G21, G40, G49, G54 to G59, G61, G64, G80, G90, G91, G92, G92.1 "
    "and G94";

std::string motion_name(Motion m) { return "G" + std::to_string(static_cast<int>(m)); }

}  // namespace

/// The modal state carried from line to line.
struct ProgramReader::ModalState {
  std::optional<Motion> motion;
  Distance distance = Distance::absolute;
  std::optional<double> feed_mm_per_min;
  PathControl path = PathControl::configured;
  std::optional<double> blend_tolerance_mm;
  int end_line = 0;    ///< line of M2/M30, 0 before it
  bool moved = false;  ///< a line before this one moves the machine
  Spindle spindle = Spindle::off;
  std::optional<double> spindle_rpm;  ///< S in force; none before the first S
};

namespace {

using Modal = ProgramReader::ModalState;

class BlockReader {
 public:
  BlockReader(int line, Modal& modal) : line_(line), modal_(modal) {}

  ProgramResult<Block> read(const LineWords& words);

 private:
  ProgramError error(int column, std::string message) const {
    return ProgramError{line_, column, std::move(message)};
  }
  std::optional<ProgramError> read_g(const RawWord& w);
  std::optional<ProgramError> read_m(const RawWord& w);
  std::optional<ProgramError> check(Block& b);
  /// The words of a tool change (T, M6): accepted only before the first move.
  std::optional<ProgramError> check_tool_change() const;
  /// A G92 or G92.1 line: its words, then the block. nullopt when it is valid.
  std::optional<ProgramError> check_shift(Block& b, int first_axis);

  int line_;
  Modal& modal_;
  std::optional<RawWord> motion_, dwell_, distance_, end_, feed_, p_, path_, work_, shift_, tool_,
      tool_change_, spindle_, speed_;
  Spindle spindle_code_ = Spindle::off;
  /// M3 / M5 and S: the spindle in force from this line on.
  std::optional<ProgramError> check_spindle(Block& b);
  std::optional<Motion> motion_code_;
  Distance distance_code_ = Distance::absolute;
  int work_code_ = 1;
  WorkShift shift_code_ = WorkShift::none;
};

std::optional<ProgramError> BlockReader::read_g(const RawWord& w) {
  const double tenths = w.value * 10.0;
  const long code = std::lround(tenths);
  const std::string written = "G" + std::string(w.text);
  if (std::abs(tenths - static_cast<double>(code)) > 1e-6)
    return error(w.column,
                 "unknown G code " + written + "; ARCHI understands " + std::string(kGCodes));
  auto once = [&](std::optional<RawWord>& slot, const char* what) -> std::optional<ProgramError> {
    if (slot)
      return error(w.column, "G" + std::string(slot->text) + " and " + written +
                                 " on one line: " + what + "; put them on separate lines");
    slot = w;
    return std::nullopt;
  };
  switch (code) {
    case 0:
    case 10:
    case 20:
    case 30:
      motion_code_ = static_cast<Motion>(code / 10);
      return once(motion_, "a line has one motion");
    case 40:
      return once(dwell_, "a line has one dwell");
    case 170:  // XY plane
    case 210:  // millimetres
    case 940:  // feed per minute
    case 400:  // cutter compensation off: ARCHI has none
    case 490:  // tool length offset off: ARCHI has none
    case 800:  // cancel canned cycle: ARCHI has none
      return std::nullopt;
    case 200:
      return error(w.column,
                   "G20 (inches) is not supported: write the program in millimetres "
                   "and use G21");
    case 180:
    case 190:
      return error(w.column, written +
                                 ": ARCHI moves in the XY plane only; use G17 or leave "
                                 "the plane out");
    case 930:
    case 950:
      return error(w.column, written +
                                 ": only feed per minute (G94, F in mm/min) is "
                                 "supported; use G94");
    case 610:
    case 640:
      return once(path_, "a line has one path control mode");
    case 900:
    case 910:
      distance_code_ = code == 900 ? Distance::absolute : Distance::incremental;
      return once(distance_, "a line has one distance mode");
    case 540:
    case 550:
    case 560:
    case 570:
    case 580:
    case 590:
      work_code_ = static_cast<int>(code - 530) / 10;
      return once(work_, "a line selects one work coordinate system");
    case 920:
    case 921:
      shift_code_ = code == 920 ? WorkShift::set : WorkShift::cancel;
      return once(shift_, "a line has one G92");
    case 100:
      return error(w.column,
                   written +
                       ": work offsets are not set from programs; set them with archi-ctl offset "
                       "or the console's Touch off, and select them here with G54 to G59");
    default:
      return error(w.column,
                   "unknown G code " + written + "; ARCHI understands " + std::string(kGCodes));
  }
}

std::optional<ProgramError> BlockReader::read_m(const RawWord& w) {
  const std::string written = "M" + std::string(w.text);
  if (w.value == 2.0 || w.value == 30.0) {
    if (end_)
      return error(w.column, "M" + std::string(end_->text) + " and " + written +
                                 " on one line: the program ends once; keep one");
    end_ = w;
    return std::nullopt;
  }
  if (w.value == 6.0) {
    if (tool_change_) return error(w.column, "M6 appears twice on this line; keep one");
    tool_change_ = w;
    return std::nullopt;
  }
  if (w.value == 7.0 || w.value == 8.0 || w.value == 9.0)
    return error(w.column, written +
                               ": ARCHI has no coolant output; remove the M7, M8 and M9 words "
                               "(or post-process the program without coolant)");
  if (w.value == 3.0 || w.value == 5.0) {
    if (spindle_)
      return error(w.column, "M" + std::string(spindle_->text) + " and " + written +
                                 " on one line: keep one");
    spindle_ = w;
    spindle_code_ = w.value == 3.0 ? Spindle::clockwise : Spindle::off;
    return std::nullopt;
  }
  if (w.value == 4.0)
    return error(w.column,
                 "M4: ARCHI's spindle output turns one way only (an on/off line); use M3, or "
                 "post-process for a spindle that turns clockwise");
  return error(w.column, "unknown M code " + written +
                             "; ARCHI understands M2 and M30 (program end) and M6 (the tool "
                             "fitted, before the first move)");
}

ProgramResult<Block> BlockReader::read(const LineWords& words) {
  Block b;
  b.line = line_;
  b.column = words.words.front().column;
  if (modal_.end_line > 0)
    return error(b.column, "nothing may follow the program end (line " +
                               std::to_string(modal_.end_line) +
                               "); delete this line or move the end below it");
  for (std::size_t k = 0; k < words.words.size(); ++k) {
    const RawWord& w = words.words[k];
    std::optional<Word>* slot = nullptr;
    switch (w.letter) {
      case 'N':
        if (k != 0)
          return error(w.column, "N (the line number) must be the first word of its line");
        if (w.value < 0.0 || w.value != std::floor(w.value))
          return error(w.column, "N" + std::string(w.text) +
                                     ": a line number is a whole number, for example N10");
        b.number = static_cast<int>(w.value);
        continue;
      case 'G':
        if (auto e = read_g(w)) return *e;
        continue;
      case 'M':
        if (auto e = read_m(w)) return *e;
        continue;
      case 'F':
        if (feed_) return error(w.column, "F appears twice on this line; keep one");
        feed_ = w;
        continue;
      case 'P':
        if (p_) return error(w.column, "P appears twice on this line; keep one");
        p_ = w;
        continue;
      case 'S':
        if (speed_) return error(w.column, "S appears twice on this line; keep one");
        if (w.value < 0.0)
          return error(w.column, "S" + std::string(w.text) +
                                     ": a spindle speed cannot be negative; write rpm, for "
                                     "example S12000");
        speed_ = w;
        continue;
      case 'T':
        if (tool_) return error(w.column, "T appears twice on this line; keep one");
        if (w.value < 0.0 || w.value != std::floor(w.value))
          return error(w.column, "T" + std::string(w.text) +
                                     ": a tool number is a whole number, for example T1");
        tool_ = w;
        continue;
      case 'X':
        slot = &b.x_mm;
        break;
      case 'Y':
        slot = &b.y_mm;
        break;
      case 'C':
        slot = &b.c_deg;
        break;
      case 'I':
        slot = &b.i_mm;
        break;
      case 'J':
        slot = &b.j_mm;
        break;
      case 'R':
        slot = &b.r_mm;
        break;
      default:
        continue;  // read_words lets no other letter through
    }
    if (*slot)
      return error(w.column, std::string(1, w.letter) + " appears twice on this line; keep one");
    *slot = Word{w.value, w.column};
  }
  if (auto e = check(b)) return *e;
  return b;
}

std::optional<ProgramError> BlockReader::check_tool_change() const {
  if (!modal_.moved || !(tool_ || tool_change_)) return std::nullopt;
  const RawWord& w = tool_ ? *tool_ : *tool_change_;
  return error(w.column, std::string(1, w.letter) + std::string(w.text) +
                             " after the first move: ARCHI has no tool changer; split the "
                             "program at the tool change (one program per tool) and fit each "
                             "tool by hand before its program");
}

std::optional<ProgramError> BlockReader::check_spindle(Block& b) {
  if (speed_) modal_.spindle_rpm = speed_->value;
  if (spindle_) {
    if (spindle_code_ == Spindle::clockwise && !modal_.spindle_rpm)
      return error(spindle_->column,
                   "M3 needs a spindle speed: write S in rpm on this line or an earlier one, for "
                   "example M3 S12000");
    modal_.spindle = spindle_code_;
  }
  b.spindle = modal_.spindle;
  b.spindle_rpm = modal_.spindle_rpm.value_or(0.0);
  return std::nullopt;
}

std::optional<ProgramError> BlockReader::check_shift(Block& b, int first_axis) {
  const std::string written = "G" + std::string(shift_->text);
  if (motion_)
    return error(motion_->column, written + " and G" + std::string(motion_->text) +
                                      " on one line: " + written +
                                      " moves nothing; put the move on its own line");
  const std::optional<Word>* arc_words[] = {&b.i_mm, &b.j_mm, &b.r_mm};
  const char* arc_names = "IJR";
  for (int k = 0; k < 3; ++k)
    if (*arc_words[k])
      return error((*arc_words[k])->column, std::string(1, arc_names[k]) + " on a " + written +
                                                " line: it takes only X, Y and C");
  if (shift_code_ == WorkShift::set && first_axis == 0)
    return error(shift_->column,
                 "G92 needs the coordinates the current point gets: write for example G92 X0 "
                 "Y0 (and C0)");
  if (shift_code_ == WorkShift::cancel && first_axis != 0)
    return error(first_axis,
                 "G92.1 cancels the shift and takes no X, Y or C; to set one, write G92 X.. Y..");
  b.shift = shift_code_;
  return std::nullopt;
}

std::optional<ProgramError> BlockReader::check(Block& b) {
  if (shift_ && dwell_)
    return error(dwell_->column, "G" + std::string(shift_->text) +
                                     " and G4 on one line: put the dwell on its own line");
  const std::optional<Word>* axes[] = {&b.x_mm, &b.y_mm, &b.c_deg};
  const std::optional<Word>* arc_words[] = {&b.i_mm, &b.j_mm, &b.r_mm};
  const char* axis_names = "XYC";
  const char* arc_names = "IJR";
  int first_axis = 0;
  for (const auto* a : axes)
    if (*a && (first_axis == 0 || (*a)->column < first_axis)) first_axis = (*a)->column;

  if (dwell_ && path_)
    return error(path_->column, "G4 (dwell) and G" + std::string(path_->text) +
                                    " on one line: both read P; put them on separate lines");
  if (dwell_) {
    if (motion_)
      return error(motion_->column, "G4 (dwell) and G" + std::string(motion_->text) +
                                        " on one line: put the dwell on its own line");
    for (int k = 0; k < 3; ++k)
      if (*axes[k])
        return error((*axes[k])->column, std::string(1, axis_names[k]) +
                                             " on a dwell line: G4 takes only P (seconds); put "
                                             "the move on its own line");
    for (int k = 0; k < 3; ++k)
      if (*arc_words[k])
        return error((*arc_words[k])->column,
                     std::string(1, arc_names[k]) + " on a dwell line: G4 takes only P (seconds)");
    if (!p_) return error(dwell_->column, "G4 (dwell) needs its time: write G4 P0.5 for 0.5 s");
    if (p_->value < 0.0)
      return error(p_->column, "P" + std::string(p_->text) +
                                   ": a dwell cannot be negative; write the time in seconds, "
                                   "for example P0.5");
    b.dwell_s = Word{p_->value, p_->column};
  } else if (p_ && !(path_ && path_->value == 64.0)) {
    return error(p_->column,
                 "P is the dwell time (G4) or the blend tolerance (G64) and needs "
                 "one of them on its line: write G4 P" +
                     std::string(p_->text) + " or G64 P" + std::string(p_->text));
  }
  if (path_) {
    if (path_->value == 61.0) {
      modal_.path = PathControl::exact_stop;
    } else {
      modal_.path = PathControl::blend;
      modal_.blend_tolerance_mm.reset();
      if (p_) {
        if (!(p_->value > 0.0))
          return error(p_->column, "P" + std::string(p_->text) +
                                       ": the blend tolerance must be above 0 mm, for example "
                                       "G64 P0.02 (G61 for exact stops)");
        modal_.blend_tolerance_mm = p_->value;
      }
    }
  }
  b.path = modal_.path;
  b.blend_tolerance_mm = modal_.blend_tolerance_mm;

  if (distance_) modal_.distance = distance_code_;
  b.distance = modal_.distance;

  if (feed_) {
    if (!(feed_->value > 0.0))
      return error(feed_->column, "F" + std::string(feed_->text) +
                                      ": the feed must be above 0 (mm/min), for example F600");
    modal_.feed_mm_per_min = feed_->value;
  }
  b.feed_mm_per_min = modal_.feed_mm_per_min;

  if (auto e = check_tool_change()) return e;
  if (auto e = check_spindle(b)) return e;
  if (work_) b.work_system = work_code_;
  if (shift_) {
    if (auto e = check_shift(b, first_axis)) return e;
    if (end_) {
      b.program_end = true;
      modal_.end_line = line_;
    }
    return std::nullopt;
  }

  if (motion_) {
    modal_.motion = motion_code_;
    b.motion_column = motion_->column;
  }
  b.motion = modal_.motion;
  const bool has_axes = first_axis != 0;
  const int motion_column = b.motion_column != 0 ? b.motion_column : b.column;

  if (has_axes && !b.motion)
    return error(first_axis,
                 "no motion mode yet: write G0 (rapid), G1 (feed), G2 or G3 (arc) "
                 "before the first X, Y or C");

  const bool arc = b.motion == Motion::arc_clockwise || b.motion == Motion::arc_counterclockwise;
  const bool has_centre = b.i_mm || b.j_mm;
  for (int k = 0; k < 3; ++k) {
    if (*arc_words[k] && !arc) {
      const std::string name(1, arc_names[k]);
      return error((*arc_words[k])->column,
                   name + " belongs to an arc (G2 or G3), but the motion here is " +
                       (b.motion ? motion_name(*b.motion) : std::string("not set")) +
                       "; write G2 or G3 on this line, or remove " + name);
    }
  }
  if (arc) {
    const std::string g = motion_name(*b.motion);
    if ((has_centre || b.r_mm) && !(b.x_mm || b.y_mm))
      return error(motion_column, g + " needs its end point: write X and/or Y (for a full "
                                      "circle, the start point itself)");
    if (has_centre && b.r_mm)
      return error(b.r_mm->column,
                   "an arc takes either its centre (I, J) or its radius (R), "
                   "not both; remove R or I and J");
    if ((b.x_mm || b.y_mm) && !has_centre && !b.r_mm)
      return error(motion_column, g +
                                      " needs its centre as I and J (relative to the start "
                                      "point) or its radius as R, for example " +
                                      g + " X10 Y0 I5 J0");
    if (has_centre && (b.i_mm ? b.i_mm->value : 0.0) == 0.0 &&
        (b.j_mm ? b.j_mm->value : 0.0) == 0.0)
      return error(b.i_mm ? b.i_mm->column : b.j_mm->column,
                   "I0 J0 puts the arc's centre on its start point: the arc has no radius. I and "
                   "J are measured from the start point");
    if (b.r_mm && b.r_mm->value == 0.0)
      return error(b.r_mm->column,
                   "R0: an arc needs a radius; write R10 (up to 180°) or R-10 "
                   "(more than 180°)");
    if (b.c_deg && !(b.x_mm || b.y_mm))
      return error(b.c_deg->column, g + " with C alone: an arc needs X and/or Y; turn with G0 "
                                        "or G1 C...");
  }
  if (has_axes && b.motion != Motion::rapid && !b.feed_mm_per_min)
    return error(motion_column, motion_name(*b.motion) +
                                    " needs a feed: write F in mm/min (for example F600) on "
                                    "this line or an earlier one");

  if (end_) {
    b.program_end = true;
    modal_.end_line = line_;
  }
  modal_.moved = modal_.moved || b.moves();
  return std::nullopt;
}

}  // namespace

ProgramReader::ProgramReader() : modal_(std::make_unique<ModalState>()) {}
ProgramReader::~ProgramReader() = default;
ProgramReader::ProgramReader(ProgramReader&&) noexcept = default;
ProgramReader& ProgramReader::operator=(ProgramReader&&) noexcept = default;

ProgramResult<std::optional<Block>> ProgramReader::read_line(std::string_view text) {
  ++line_;
  auto words = program_detail::read_words(text, line_);
  if (!words) return words.error();
  if (words->words.empty()) return std::optional<Block>{};
  auto block = BlockReader(line_, *modal_).read(*words);
  if (!block) return block.error();
  moves_ = moves_ || block->moves();
  last_line_ = block->line;
  last_column_ = block->column;
  return std::optional<Block>{std::move(block).value()};
}

std::optional<ProgramError> ProgramReader::finish() const {
  if (last_line_ == 0)
    return ProgramError{1, 1,
                        "the program is empty: write its moves (G0, G1, G2, G3) and end "
                        "it with M2"};
  if (!moves_)
    return ProgramError{last_line_, last_column_,
                        "the program moves nothing: it needs at least one G0, G1, G2 or G3 with "
                        "X, Y or C"};
  if (modal_->end_line == 0)
    return ProgramError{last_line_, last_column_,
                        "the program has no end: add M2 (or M30) on a line after the last block; "
                        "a program without one may have been cut short"};
  return std::nullopt;
}

ParsedProgram parse_program(std::string_view text) { return parse_program(text, {}); }

ParsedProgram parse_program(std::string_view text, const std::function<bool(int line)>& progress) {
  constexpr int kProgressLines = 4096;
  Program program;
  ProgramReader reader;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    if (progress && (reader.line() + 1) % kProgressLines == 0 && !progress(reader.line() + 1))
      return ProgramError{reader.line() + 1, 0, "parsing cancelled"};
    auto block = reader.read_line(text.substr(begin, end - begin));
    if (!block) return block.error();
    if (*block) program.blocks.push_back(**block);
    if (end == text.size()) break;
    begin = end + 1;
  }
  if (auto e = reader.finish()) return *e;
  return program;
}

}  // namespace archi
