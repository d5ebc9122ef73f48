// subject_summaries (studies/study.h): ED and ES from complete frames, and
// from all frames when fewer than two are complete.
#include <gtest/gtest.h>

#include <cstdio>

#include "studies/study.h"

using namespace rvbench::studies;

namespace {
CaseResult frame_case(int frame, double ml, bool complete) {
  char key[64];
  std::snprintf(key, sizeof key, "subject/variant/%03d/method", frame);
  // Built in one aggregate: g++ 12 warns falsely (-Wrestrict) on assigning
  // literals to the string members one by one.
  CaseResult c;
  c.key = key;
  c.subject = "subject";
  c.variant = "variant";
  c.method = "method";
  c.frame = frame;
  c.volume_ml = ml;
  c.complete = complete;
  return c;
}
}  // namespace

TEST(SubjectSummaries, IncompleteFramesAreLeftOutOfEdAndEs) {
  // Frame 1 lacks a slice (its volume too low): ES comes from frame 2.
  const auto s = subject_summaries(
      {frame_case(0, 150, true), frame_case(1, 40, false), frame_case(2, 60, true)});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["ed_frame"], 0);
  EXPECT_EQ(s[0]["es_frame"], 2);
  EXPECT_EQ(s[0]["excluded_frames"], nlohmann::json::array({1}));
  EXPECT_FALSE(s[0].contains("incomplete_frames_used"));
}

TEST(SubjectSummaries, TwoFramesOneIncompleteStillGiveAStrokeVolume) {
  // A study of ED and ES frames only, ES lacking its basal slice: one frame
  // cannot be both; both are used and the incomplete one is named.
  const auto s = subject_summaries({frame_case(0, 150, true), frame_case(4, 55, false)});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["ed_frame"], 0);
  EXPECT_EQ(s[0]["es_frame"], 4);
  EXPECT_DOUBLE_EQ(s[0]["sv_ml"].get<double>(), 95);
  EXPECT_TRUE(s[0]["excluded_frames"].empty());
  EXPECT_EQ(s[0]["incomplete_frames_used"], nlohmann::json::array({4}));
}
