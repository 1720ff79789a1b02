// The operator's feed alone: the override granted within what the motion's check covered,
// what the reply says of it, and single block.
#include "operator_feed.hpp"

#include <gtest/gtest.h>

namespace archi {
namespace {

TEST(OperatorFeed, TheOverrideIsGrantedWithinTheMotionsFeedLimit) {
  OperatorFeed feed;
  EXPECT_EQ(feed.granted(1.2), 1.0) << "100 % to start with";
  MessageText t;
  feed.set_override(1.5, true, 1.2, t);
  EXPECT_EQ(feed.override_asked(), 1.5);
  EXPECT_EQ(feed.granted(1.2), 1.2);
  EXPECT_EQ(feed.granted(2.0), 1.5);
  EXPECT_EQ(t.view(),
            "feed override 150 %, this motion runs at most 120 % (its plan check: drive limits)");
}

TEST(OperatorFeed, TheReplyNamesTheLimitOnlyWhenAMotionFollowsBelowIt) {
  OperatorFeed feed;
  MessageText within;
  feed.set_override(0.5, true, 1.2, within);
  EXPECT_EQ(within.view(), "feed override 50 %");
  MessageText at_rest;
  feed.set_override(1.5, false, 1.2, at_rest);
  EXPECT_EQ(at_rest.view(), "feed override 150 %");
}

TEST(OperatorFeed, SingleBlockIsSaidAndShown) {
  OperatorFeed feed;
  EXPECT_FALSE(feed.single_block());
  MessageText on;
  feed.set_single_block(true, on);
  EXPECT_TRUE(feed.single_block());
  EXPECT_EQ(on.view(),
            "single block: a program pauses at the end of each block (Resume runs the next)");
  StatusSnapshot st{};
  feed.fill_status(st);
  EXPECT_TRUE(st.single_block);
  EXPECT_EQ(st.feed_override, 1.0);
  MessageText off;
  feed.set_single_block(false, off);
  EXPECT_EQ(off.view(), "single block off");
  EXPECT_FALSE(feed.single_block());
}

}  // namespace
}  // namespace archi
