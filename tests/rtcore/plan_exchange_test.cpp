// The plan exchange and the replies alone, the planner served on the test's thread: a check's
// verdict comes back on a later tick, to the holder that asked; a cancelled check is answered at
// once and its late verdict dropped; a busy planner refuses; every reply carries its holder's
// token and is counted.
#include "plan_exchange.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

constexpr std::uint64_t kHolder = 42;
constexpr std::uint64_t kOtherHolder = 43;

struct PlanExchangeTest : ::testing::Test {
  /// The paper's move, command 7.
  static PlanRequest paper_move() {
    PlanRequest r;
    r.sequence = 7;
    r.kind = CommandKind::move;
    r.profile = kPaperMoveProfile;
    r.from = to_wire(kPaperMoveStart);
    r.to = to_wire(kPaperMoveEnd);
    r.duration = kPaperMoveDuration;
    return r;
  }
  /// A strategy change (command 9) checked against the rest of `move`, the whole of it.
  static PlanRequest strategy_change(const Segment& move) {
    PlanRequest r;
    r.sequence = 9;
    r.kind = CommandKind::select_strategy;
    r.segments = SegmentWindow{&move, 1};
    r.count = 1;
    return r;
  }
  static PlanExchange::Asked asked_by(std::uint64_t holder) {
    PlanExchange::Asked a;
    a.context.holder = holder;
    a.from = kPaperMoveStart;
    return a;
  }
  /// Every reply published, oldest first.
  std::vector<ReplyRecord> replies_sent() const {
    std::vector<ReplyRecord> out;
    std::uint64_t cursor = 0, lost = 0;
    ReplyRecord r;
    while (area->replies.read(cursor, &r, 1, lost) == 1) out.push_back(r);
    return out;
  }

  MachineConfig config;
  std::unique_ptr<CoreArea> area = std::make_unique<CoreArea>();
  Publisher publisher{*area};
  CommandReplies replies{*area, publisher};
  Planner planner{config.machine};
  PlanExchange plans{planner, replies, config.control};
};

TEST_F(PlanExchangeTest, AReplyCarriesTheTokenOfTheHolderItAnswersAndIsCounted) {
  replies.reply(kHolder, 7, true, RejectReason::wrong_state, "drives off");
  replies.reply(kOtherHolder, 8, false, RejectReason::not_homed, "not homed");
  const std::vector<ReplyRecord> sent = replies_sent();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].token, kHolder);
  EXPECT_EQ(sent[0].reply.sequence, 7u);
  EXPECT_TRUE(sent[0].reply.accepted);
  EXPECT_EQ(sent[0].reply.reason, RejectReason::none) << "an accepted reply has no reason";
  EXPECT_EQ(sent[0].reply.message(), "drives off");
  EXPECT_EQ(sent[1].token, kOtherHolder);
  EXPECT_FALSE(sent[1].reply.accepted);
  EXPECT_EQ(sent[1].reply.reason, RejectReason::not_homed);
  EXPECT_EQ(replies.accepted(), 1u);
  EXPECT_EQ(replies.rejected(), 1u);
}

TEST_F(PlanExchangeTest, AVerdictComesBackOnlyOnceThePlannerHasCheckedIt) {
  ASSERT_TRUE(plans.submit(paper_move(), asked_by(kHolder)));
  EXPECT_TRUE(plans.pending());
  EXPECT_EQ(plans.kind(), CommandKind::move);
  EXPECT_FALSE(plans.take().has_value()) << "not checked yet";
  EXPECT_TRUE(plans.pending());
  ASSERT_TRUE(planner.serve_once());
  const std::optional<PlanResult> r = plans.take();
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->ok) << text_of(r->text);
  EXPECT_EQ(r->sequence, 7u);
  EXPECT_FALSE(plans.pending());
  EXPECT_TRUE(replies_sent().empty()) << "the core answers once it has acted on the verdict";
}

TEST_F(PlanExchangeTest, TheAnswerGoesToTheHolderThatAskedEvenAfterAnotherTookTheChannel) {
  ASSERT_TRUE(plans.submit(paper_move(), asked_by(kHolder)));
  ASSERT_TRUE(planner.serve_once());
  ASSERT_TRUE(plans.take().has_value());
  plans.answer(false, RejectReason::wrong_state, "another client took the command channel");
  const std::vector<ReplyRecord> sent = replies_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].token, kHolder);
  EXPECT_EQ(sent[0].reply.sequence, 7u);
  EXPECT_EQ(sent[0].reply.reason, RejectReason::wrong_state);
}

TEST_F(PlanExchangeTest, ACancelledCheckIsAnsweredAtOnceAndOnlyOnceAndItsLateVerdictDropped) {
  ASSERT_TRUE(plans.submit(paper_move(), asked_by(kHolder)));
  EXPECT_TRUE(plans.cancel("cancelled: a stop came"));
  EXPECT_FALSE(plans.cancel("cancelled again")) << "answered already";
  std::vector<ReplyRecord> sent = replies_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].token, kHolder);
  EXPECT_EQ(sent[0].reply.reason, RejectReason::plan_cancelled);
  EXPECT_EQ(sent[0].reply.message(), "cancelled: a stop came");
  EXPECT_TRUE(plans.pending()) << "the planner may still read the segments";
  planner.serve_once();
  EXPECT_FALSE(plans.take().has_value()) << "the late verdict is dropped";
  EXPECT_FALSE(plans.pending());
  EXPECT_EQ(replies_sent().size(), 1u);
}

TEST_F(PlanExchangeTest,
       AStrategyChangeCheckedAgainstTheRestOfAMoveKeepsWhatWasAskedUntilItsVerdict) {
  const Segment move = line_segment(kPaperMoveStart, kPaperMoveEnd, 1.0);
  PlanRequest r = strategy_change(move);
  r.start_time = 0.5;
  PlanExchange::Asked asked = asked_by(kHolder);
  asked.strategy = Strategy::two_arm;
  asked.preload = 40.0;
  asked.motion = 3;
  ASSERT_TRUE(plans.submit(r, asked));
  EXPECT_FALSE(plans.take().has_value());
  EXPECT_EQ(plans.asked().strategy, Strategy::two_arm);
  EXPECT_EQ(plans.asked().preload, 40.0);
  EXPECT_EQ(plans.asked().motion, 3u);
  ASSERT_TRUE(planner.serve_once());
  const std::optional<PlanResult> verdict = plans.take();
  ASSERT_TRUE(verdict.has_value());
  EXPECT_EQ(verdict->kind, CommandKind::select_strategy);
}

TEST_F(PlanExchangeTest, ACancelledStrategyChangeSaysTheStrategyIsUnchanged) {
  const Segment move = line_segment(kPaperMoveStart, kPaperMoveEnd, 1.0);
  ASSERT_TRUE(plans.submit(strategy_change(move), asked_by(kHolder)));
  ASSERT_TRUE(plans.cancel("cancelled: a fault cut the drives"));
  const std::vector<ReplyRecord> sent = replies_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].reply.reason, RejectReason::plan_cancelled);
  EXPECT_NE(sent[0].reply.message().find("strategy unchanged"), std::string_view::npos)
      << sent[0].reply.message();
}

TEST_F(PlanExchangeTest, ABusyPlannerRefusesTheCommandAndNothingIsPending) {
  while (planner.request(paper_move()) != 0) {
  }
  EXPECT_FALSE(plans.submit(paper_move(), asked_by(kHolder)));
  EXPECT_FALSE(plans.pending());
  const std::vector<ReplyRecord> sent = replies_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].token, kHolder);
  EXPECT_EQ(sent[0].reply.sequence, 7u);
  EXPECT_EQ(sent[0].reply.reason, RejectReason::wrong_state);
  EXPECT_EQ(sent[0].reply.message(), "the planner is busy; send it again");
}

TEST_F(PlanExchangeTest, AVerdictForAnotherTicketIsNotThePendingChecks) {
  ASSERT_NE(planner.request(paper_move()), 0u);  // an earlier request, not this exchange's
  ASSERT_TRUE(plans.submit(paper_move(), asked_by(kHolder)));
  ASSERT_TRUE(planner.serve_once());
  ASSERT_TRUE(planner.serve_once());
  EXPECT_FALSE(plans.take().has_value()) << "the earlier ticket's verdict";
  EXPECT_TRUE(plans.pending());
  EXPECT_TRUE(plans.take().has_value());
  EXPECT_FALSE(plans.pending());
}

TEST(MotionContext, AChangeIsNamedHolderFirstThenStrategyThenGains) {
  MotionContext then;
  MotionContext now = then;
  now.kp[1] = 5.0;
  now.preload = 10.0;
  MessageText t;
  describe_change(then, now, t);
  EXPECT_EQ(t.view(), "the strategy or preload changed");
  now.holder = kOtherHolder;
  MessageText h;
  describe_change(then, now, h);
  EXPECT_EQ(h.view(), "another client took the command channel");
}

}  // namespace
}  // namespace archi
