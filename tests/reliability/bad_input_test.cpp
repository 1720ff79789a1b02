// Bad input written raw into a real core's command ring: damaged and cut-short records, unknown
// kinds, enum values out of range, and a NaN or an infinity in every floating-point field of
// every command kind (the fields enumerated by offset, not by hand). Each is refused with its
// reason, its sequence echoed, and nothing about the machine changes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <iostream>
#include <limits>

#include "archi/trajectory/path.hpp"
#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::kEnd;
using test::kStart;

/// One double of the record: where it is and which command kind reads it.
struct DoubleField {
  const char* name;
  std::size_t offset;
  CommandKind read_by;
};

#define ARCHI_FIELD(member, index, kind)                                          \
  DoubleField {                                                                   \
#member "[" #index "]", offsetof(Command, member) + (index) * sizeof(double), \
        CommandKind::kind                                                         \
  }
#define ARCHI_SCALAR(member, kind) \
  DoubleField { #member, offsetof(Command, member), CommandKind::kind }

/// Every double in Command, in record order.
std::vector<DoubleField> double_fields() {
  std::vector<DoubleField> f{
      ARCHI_FIELD(pose, 0, move),
      ARCHI_FIELD(pose, 1, move),
      ARCHI_FIELD(pose, 2, move),
      ARCHI_FIELD(velocity, 0, jog),
      ARCHI_FIELD(velocity, 1, jog),
      ARCHI_FIELD(velocity, 2, jog),
      ARCHI_SCALAR(duration, move),
      ARCHI_SCALAR(lease, jog),
      ARCHI_SCALAR(value, feed_override),
      ARCHI_FIELD(kp, 0, set_gains),
      ARCHI_FIELD(kp, 1, set_gains),
      ARCHI_FIELD(kp, 2, set_gains),
      ARCHI_FIELD(kd, 0, set_gains),
      ARCHI_FIELD(kd, 1, set_gains),
      ARCHI_FIELD(kd, 2, set_gains),
      ARCHI_FIELD(segment.start, 0, program_segment),
      ARCHI_FIELD(segment.start, 1, program_segment),
      ARCHI_FIELD(segment.start, 2, program_segment),
      ARCHI_FIELD(segment.end, 0, program_segment),
      ARCHI_FIELD(segment.end, 1, program_segment),
      ARCHI_FIELD(segment.end, 2, program_segment),
      ARCHI_FIELD(segment.center, 0, program_segment),
      ARCHI_FIELD(segment.center, 1, program_segment),
      ARCHI_SCALAR(segment.duration, program_segment),
      ARCHI_FIELD(segment.law, 0, program_segment),
      ARCHI_FIELD(segment.law, 1, program_segment),
      ARCHI_FIELD(segment.law, 2, program_segment),
      ARCHI_FIELD(segment.law, 3, program_segment),
      ARCHI_FIELD(segment.theta, 0, program_segment),
      ARCHI_FIELD(segment.theta, 1, program_segment),
      ARCHI_SCALAR(segment.spindle_rpm, program_segment),
      ARCHI_FIELD(work_offset, 0, set_work_offset),
      ARCHI_FIELD(work_offset, 1, set_work_offset),
      ARCHI_FIELD(work_offset, 2, set_work_offset),
  };
  f.push_back(ARCHI_SCALAR(value, select_strategy));  // `value` is read by two kinds
  return f;
}

/// The record bytes are all accounted for: header (16) + the doubles above + the segment's
/// 8 bytes of small fields + the work system and its padding word. If Command grows a field
/// this test must learn about it.
static_assert(sizeof(Command) == 16 + 34 * sizeof(double) + 8 + 8,
              "Command changed: update double_fields()");

/// A valid command of each kind that reads doubles (accepted as is while enabled at kStart).
Command valid(CommandKind kind) {
  switch (kind) {
    case CommandKind::move:
      return Command::move(kEnd, 2.0, Profile::sine_ramp);
    case CommandKind::jog:
      return Command::jog(PoseRate(0.05, 0.0, 0.0), 0.1);
    case CommandKind::feed_override:
      return Command::feed_override(0.5);
    case CommandKind::select_strategy:
      return Command::select_strategy(Strategy::two_arm, 10.0);
    case CommandKind::set_gains:
      return Command::set_gains({2e5, 2e5, 1e3}, {2e3, 2e3, 8.0});
    case CommandKind::program_segment:
      return Command::program_segment(line_segment(kStart, kEnd, 2.0));
    case CommandKind::set_work_offset:
      return Command::set_work_offset(2, Pose(0.01, -0.02, 0.1));
    default:
      return Command::make(kind);
  }
}

/// What must not change when a command is refused.
struct Observed {
  CoreState state;
  FaultCode fault;
  Vec3 setpoint;
  Strategy strategy;
  double preload;
  Vec3 kp, kd;
  double feed;
  ProgramState program;
  std::int32_t segments;
  bool drives;
  WorkOffsets work_offsets;
  bool operator==(const Observed&) const = default;
};
Observed observe(const StatusSnapshot& s) {
  return {
      s.state, s.fault,         s.setpoint, s.strategy,         s.preload,        s.kp,
      s.kd,    s.feed_override, s.program,  s.program_segments, s.drives_enabled, s.work_offsets};
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    shm_ = test::unique_shm_name();
    core_ = test::start_core(shm_, {"--config", ARCHI_SOURCE_DIR "/resources/archi.toml"});
    watcher_.emplace(test::connect_when_up(shm_));
    channel_.emplace(shm_);
    const auto r = channel_->send(Command::make(CommandKind::enable));
    ASSERT_TRUE(r && r->accepted);
    // The watcher holds no channel; the raw channel's heartbeat is kept meanwhile.
    ASSERT_TRUE(test::wait_until(
        2s,
        [&] {
          const StatusSnapshot s = watcher_->status();
          return test::holding(s) && s.commands_accepted >= 1;
        },
        [&] { channel_->beat(); }))
        << "not holding after enable";
    before_ = watcher_->status();
  }

  /// `c` pushed as is: refused with `reason`, `expected_sequence` echoed.
  void expect_refused(const Command& c, RejectReason reason, const std::string& what,
                      std::optional<std::uint32_t> expected_sequence = {}) {
    const auto r = channel_->send_raw(c);
    ++sent_;
    ASSERT_TRUE(r) << what << ": no reply with sequence " << c.sequence;
    EXPECT_EQ(r->sequence, expected_sequence.value_or(c.sequence)) << what;
    EXPECT_FALSE(r->accepted) << what;
    EXPECT_EQ(r->reason, reason) << what << ": " << r->message();
    EXPECT_FALSE(r->message().empty()) << what;
  }
  Command sealed(Command c) {
    c.sequence = channel_->next();
    c.checksum = command_checksum(c);
    return c;
  }
  /// Nothing changed and every record sent was counted as rejected.
  void expect_unchanged() {
    // Every reply has come back: wait for the status to count them all, and for one more
    // publication after that.
    EXPECT_TRUE(test::wait_until(
        2s,
        [&] { return watcher_->status().commands_rejected >= before_.commands_rejected + sent_; },
        [&] { channel_->beat(); }))
        << "the status never counted the " << sent_ << " rejections";
    EXPECT_TRUE(test::status_republished(*watcher_, watcher_->status().tick));
    const StatusSnapshot after = watcher_->status();
    EXPECT_EQ(observe(after), observe(before_));
    EXPECT_EQ(after.commands_rejected, before_.commands_rejected + sent_);
    EXPECT_EQ(after.commands_accepted, before_.commands_accepted);
    EXPECT_LT(std::hypot(after.pose[0] - before_.pose[0], after.pose[1] - before_.pose[1]), 1e-5);
    std::cout << "[measured] " << sent_ << " bad records refused, state " << state_name(after.state)
              << ", setpoint unchanged\n";
  }

  std::string shm_;
  std::unique_ptr<test::Process> core_;
  std::optional<CoreClient> watcher_;
  std::optional<test::RawChannel> channel_;
  StatusSnapshot before_{};
  std::uint64_t sent_ = 0;
};

TEST_F(BadInput, EveryByteFlippedAfterTheChecksumIsACorruptRecord) {
  const Command base = sealed(valid(CommandKind::program_segment));
  unsigned char bytes[sizeof(Command)];
  for (std::size_t i = 0; i < sizeof(Command); ++i) {
    std::memcpy(bytes, &base, sizeof bytes);
    bytes[i] ^= 0x5a;
    Command damaged;
    std::memcpy(&damaged, bytes, sizeof bytes);
    expect_refused(damaged, RejectReason::corrupt_record, "byte " + std::to_string(i) + " flipped",
                   damaged.sequence);
  }
  expect_unchanged();
}

TEST_F(BadInput, RecordsCutShortAreCorrupt) {
  // A writer that died mid-record: the tail of the slot still zero (or stale).
  const Command base = sealed(valid(CommandKind::program_segment));
  // Up to the segment's duration, its last field that is not zero (the spindle speed and the
  // work offset fields after it are zero in this program_segment).
  const std::size_t last = offsetof(Command, segment) + offsetof(WireSegment, duration);
  for (std::size_t keep : {8ul, 12ul, 16ul, 64ul, 136ul, 200ul, last}) {
    unsigned char bytes[sizeof(Command)] = {};
    std::memcpy(bytes, &base, keep);
    Command cut;
    std::memcpy(&cut, bytes, sizeof bytes);
    expect_refused(cut, RejectReason::corrupt_record,
                   "first " + std::to_string(keep) + " bytes only");
  }
  // And the stale tail of another record.
  Command other = sealed(valid(CommandKind::move));
  std::memcpy(reinterpret_cast<unsigned char*>(&other), &base, 100);
  expect_refused(other, RejectReason::corrupt_record, "head of one record, tail of another");
  expect_unchanged();
}

TEST_F(BadInput, UnknownKindsAndOutOfRangeEnumsAreRefused) {
  int first_unknown = 1;  // the first number after the kinds this build knows
  while (command_name(static_cast<CommandKind>(first_unknown)) != "unknown") ++first_unknown;
  for (int kind : {0, first_unknown, 99, 255, 256, 65535}) {
    Command c = Command::make(CommandKind::ping);
    c.kind = static_cast<CommandKind>(static_cast<std::uint16_t>(kind));
    expect_refused(sealed(c), RejectReason::unknown_command, "kind " + std::to_string(kind));
  }
  for (int p : {2, 3, 127, 255}) {
    Command c = valid(CommandKind::move);
    c.profile = static_cast<Profile>(static_cast<std::uint8_t>(p));
    expect_refused(sealed(c), RejectReason::unknown_value, "move profile " + std::to_string(p));
    if (p != static_cast<int>(Profile::path)) {  // a program segment may have the path law
      c = valid(CommandKind::program_segment);
      c.segment.profile = static_cast<Profile>(static_cast<std::uint8_t>(p));
      expect_refused(sealed(c), RejectReason::unknown_value,
                     "segment profile " + std::to_string(p));
    }
    c = valid(CommandKind::program_segment);
    c.segment.kind = static_cast<SegmentKind>(static_cast<std::uint8_t>(p));
    expect_refused(sealed(c), RejectReason::unknown_value, "segment kind " + std::to_string(p));
  }
  for (int s : {-1, 3, 4, 1000, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()}) {
    Command c = valid(CommandKind::select_strategy);
    c.strategy = static_cast<Strategy>(s);
    expect_refused(sealed(c), RejectReason::unknown_value, "strategy " + std::to_string(s));
  }
  for (int d : {0, 2, -2, 127, -128}) {
    Command c = valid(CommandKind::program_segment);
    c.segment = to_wire(arc_segment(Pose(1.15, -0.5, 0.0), Pose(1.25, -0.5, 0.0),
                                    Eigen::Vector2d(1.2, -0.5), 1, 1.0));
    c.segment.direction = static_cast<std::int8_t>(d);
    expect_refused(sealed(c), RejectReason::unknown_value, "arc direction " + std::to_string(d));
  }
  expect_unchanged();
}

TEST_F(BadInput, NanOrInfinityInEveryFieldOfEveryKindIsRefusedAsNotFinite) {
  const double specials[] = {
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::signaling_NaN(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  std::size_t cases = 0;
  for (const DoubleField& f : double_fields()) {
    for (double x : specials) {
      Command c = valid(f.read_by);
      std::memcpy(reinterpret_cast<unsigned char*>(&c) + f.offset, &x, sizeof x);
      expect_refused(
          sealed(c), RejectReason::not_finite,
          std::string(command_name(f.read_by)) + " with " + f.name + " = " + std::to_string(x));
      ++cases;
    }
  }
  std::cout << "[measured] " << cases << " non-finite fields refused as not finite\n";
  expect_unchanged();
}

TEST_F(BadInput, NanInFieldsAKindDoesNotReadIsIgnored) {
  // The protocol reads only the fields a kind names: a ping with every double NaN is still a
  // ping (accepted, nothing moves); a move with NaN gains is still judged on its target.
  Command ping = Command::make(CommandKind::ping);
  Command move = valid(CommandKind::move);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const DoubleField& f : double_fields()) {
    std::memcpy(reinterpret_cast<unsigned char*>(&ping) + f.offset, &nan, sizeof nan);
    if (f.read_by != CommandKind::move)
      std::memcpy(reinterpret_cast<unsigned char*>(&move) + f.offset, &nan, sizeof nan);
  }
  const auto r = channel_->send(ping);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->accepted) << r->message();
  const auto m = channel_->send(move);
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->accepted) << m->message();
  // The move takes 2 s: until it has ended at its target (the channel's heartbeat kept).
  const auto arrived = [&] {
    const StatusSnapshot s = watcher_->status();
    return s.state != CoreState::moving &&
           std::hypot(s.pose[0] - kEnd.x(), s.pose[1] - kEnd.y()) < 1e-4;
  };
  EXPECT_TRUE(test::wait_until(5s, arrived, [&] { channel_->beat(); }));
  const StatusSnapshot st = watcher_->status();
  EXPECT_EQ(st.state, CoreState::enabled) << st.fault_message();
  EXPECT_LT(std::hypot(st.pose[0] - kEnd.x(), st.pose[1] - kEnd.y()), 1e-4);
  EXPECT_EQ(st.kp, before_.kp);
}

}  // namespace
}  // namespace archi
