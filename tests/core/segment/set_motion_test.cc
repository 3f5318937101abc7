#include "core/segment/set_motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/common/rng.h"
#include "core/segment/classical.h"
#include "core/segment/metrics.h"
#include "core/segment/temporal.h"
#include "tests/core/segment/synthetic_clip.h"

namespace swan::segment {
namespace {

constexpr int kWidth = 192;
constexpr int kHeight = 108;
constexpr int kFrames = 24;
// A sideways tracking camera: the far wall slides this many px per frame, the floor (nearer)
// twice as far, a prop standing in front of the wall in between; the followed subject stays.
constexpr int kWallShiftPx = 2;
constexpr int kPropShiftPx = 3;
constexpr int kFloorShiftPx = 4;
constexpr int kHorizon = kHeight * 3 / 5;
const cv::Rect kPropRect(20, 30, 36, 40);  // where the prop is in frame 0
const cv::Point kSubjectCentre(kWidth / 2 + 10, kHeight / 2);
constexpr int kSubjectRadius = 16;

// A textured surface (BGR): 12 px blocks of random colours with strong per-pixel noise, so the
// flow is measurable everywhere.
cv::Mat Surface(int width, int height, std::uint64_t seed) {
  return testing::BlockTexture(width, height, 12, {40, 40, 40}, {180, 180, 180}, 20, seed);
}

struct TrackingClip {
  std::vector<cv::Mat> frames;  // BGR
  std::vector<cv::Mat> truth;   // the subject, CV_8UC1 0/255
  std::vector<cv::Mat> prop;    // the prop, CV_8UC1 0/255
};

// The set slides left under the camera at depth-dependent speeds; `shift_scale` 0 is a still
// camera. The subject is a textured yellow disc the camera follows.
TrackingClip MakeTrackingClip(double shift_scale = 1.0, bool plain = false) {
  const int span = kWidth + kFloorShiftPx * kFrames + 8;
  const cv::Mat wall = plain ? cv::Mat(kHeight, span, CV_8UC3, cv::Scalar(150, 140, 130))
                             : Surface(span, kHeight, 11);
  const cv::Mat floor = plain ? cv::Mat(kHeight, span, CV_8UC3, cv::Scalar(90, 110, 120))
                              : Surface(span, kHeight, 12);
  const cv::Mat prop = Surface(kPropRect.width, kPropRect.height, 13);
  const cv::Mat subject_texture = Surface(2 * kSubjectRadius + 1, 2 * kSubjectRadius + 1, 14);
  TrackingClip clip;
  for (int t = 0; t < kFrames; ++t) {
    const auto shift = [&](int px) { return static_cast<int>(std::lround(shift_scale * px * t)); };
    cv::Mat f(kHeight, kWidth, CV_8UC3);
    wall(cv::Rect(shift(kWallShiftPx), 0, kWidth, kHorizon)).copyTo(f.rowRange(0, kHorizon));
    floor(cv::Rect(shift(kFloorShiftPx), kHorizon, kWidth, kHeight - kHorizon))
        .copyTo(f.rowRange(kHorizon, kHeight));
    cv::Mat prop_mask = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    const cv::Rect at(kPropRect.x - shift(kPropShiftPx), kPropRect.y, kPropRect.width,
                      kPropRect.height);
    const cv::Rect visible = at & cv::Rect(0, 0, kWidth, kHeight);
    if (visible.area() > 0) {
      prop(cv::Rect(visible.x - at.x, visible.y - at.y, visible.width, visible.height))
          .copyTo(f(visible));
      prop_mask(visible).setTo(255);
    }
    cv::Mat mask = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::circle(mask, kSubjectCentre, kSubjectRadius, cv::Scalar(255), cv::FILLED);
    const cv::Rect box(kSubjectCentre.x - kSubjectRadius, kSubjectCentre.y - kSubjectRadius,
                       2 * kSubjectRadius + 1, 2 * kSubjectRadius + 1);
    cv::Mat yellow;
    cv::addWeighted(subject_texture, 0.4, cv::Mat(box.size(), CV_8UC3, cv::Scalar(30, 200, 230)),
                    0.6, 0.0, yellow);
    yellow.copyTo(f(box), mask(box));
    prop_mask.setTo(0, mask);
    clip.frames.push_back(f);
    clip.truth.push_back(mask);
    clip.prop.push_back(prop_mask);
  }
  return clip;
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

SetMotion Analyse(const TrackingClip& clip, int t, int other, const SetMotionParams& params = {}) {
  const cv::Mat gray = Gray(clip.frames[static_cast<std::size_t>(t)]);
  const cv::Mat other_gray = Gray(clip.frames[static_cast<std::size_t>(other)]);
  return AnalyseSetMotion(gray, other_gray, MeasureSetTexture(gray, params),
                          BackwardFlow(gray, other_gray, FlowQuality::kAccurate), params);
}

// Mean probability over `where`; the share of `where` that was judged; and of that, the share
// judged set (below 0.5).
double MeanOver(const cv::Mat& prob, const cv::Mat& where) { return cv::mean(prob, where)[0]; }
double JudgedShare(const SetMotion& motion, const cv::Mat& where) {
  return static_cast<double>(cv::countNonZero(motion.judged & where)) /
         std::max(1, cv::countNonZero(where));
}
double SetShare(const SetMotion& motion, const cv::Mat& where) {
  const cv::Mat judged = (motion.judged != 0) & where;
  return static_cast<double>(cv::countNonZero((motion.foreground_probability < 0.5F) & judged)) /
         std::max(1, cv::countNonZero(judged));
}

TEST(SetMotionTest, ATranslatingCameraTellsTheFollowedSubjectFromTheSet) {
  // The subject's interior must be clearly subject, the set clearly set where judged, and most of
  // the set judged (the rest: edges along the direction of motion, which say nothing).
  constexpr double kMinSubjectProbability = 0.75;
  constexpr double kMinSetShare = 0.95;
  constexpr double kMinJudgedShare = 0.6;
  const TrackingClip clip = MakeTrackingClip();
  const SetMotion motion = Analyse(clip, 10, 9);
  ASSERT_TRUE(motion.usable) << motion.reason;
  EXPECT_GE(motion.inlier_fraction, 0.8);
  // A sideways move: the epipole is at infinity along the image's x axis.
  EXPECT_LT(std::abs(motion.epipole[2]), 0.2 * std::abs(motion.epipole[0]));
  EXPECT_LT(std::abs(motion.epipole[1]), 0.2 * std::abs(motion.epipole[0]));
  // The far set is the wall, moving 2 px per frame.
  EXPECT_NEAR(motion.far_parallax, kWallShiftPx, 0.5);

  const cv::Mat& truth = clip.truth[10];
  cv::Mat interior;
  cv::erode(truth, interior, cv::Mat(), cv::Point(-1, -1), 3);
  cv::Mat set;
  cv::dilate(truth, set, cv::Mat(), cv::Point(-1, -1), 4);
  set = set == 0;
  // Where judged (a pixel weakly textured but not flat says nothing), clearly subject.
  EXPECT_GE(JudgedShare(motion, interior), kMinJudgedShare);
  EXPECT_GE(MeanOver(motion.foreground_probability, interior & (motion.judged != 0)),
            kMinSubjectProbability);
  EXPECT_GE(JudgedShare(motion, set), kMinJudgedShare);
  EXPECT_GE(SetShare(motion, set), kMinSetShare);
  // The prop in front of the wall moves faster than the wall: set, not subject.
  cv::Mat prop_interior;
  cv::erode(clip.prop[10], prop_interior, cv::Mat(), cv::Point(-1, -1), 3);
  EXPECT_GE(JudgedShare(motion, prop_interior), kMinJudgedShare);
  EXPECT_GE(SetShare(motion, prop_interior), kMinSetShare);
}

TEST(SetMotionTest, TheFirstFrameCanBeComparedWithTheNext) {
  const TrackingClip clip = MakeTrackingClip();
  const SetMotion motion = Analyse(clip, 0, 1);
  ASSERT_TRUE(motion.usable) << motion.reason;
  cv::Mat interior;
  cv::erode(clip.truth[0], interior, cv::Mat(), cv::Point(-1, -1), 3);
  EXPECT_GE(JudgedShare(motion, interior), 0.6);
  EXPECT_GE(MeanOver(motion.foreground_probability, interior & (motion.judged != 0)), 0.75);
}

TEST(SetMotionTest, AStillCameraGivesNoCue) {
  const TrackingClip clip = MakeTrackingClip(0.0);
  const SetMotion motion = Analyse(clip, 10, 9);
  EXPECT_FALSE(motion.usable);
  EXPECT_EQ(motion.reason, "the set barely moves");
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(motion.foreground_probability, &lo, &hi);
  EXPECT_EQ(lo, 0.5);
  EXPECT_EQ(hi, 0.5);
}

TEST(SetMotionTest, APlainSetIsLeftToTheColourModel) {
  const TrackingClip clip = MakeTrackingClip(1.0, /*plain=*/true);
  const cv::Mat gray = Gray(clip.frames[10]);
  const SetMotionParams params;
  EXPECT_FALSE(MeasureSetTexture(gray, params).Enough(params));
  EXPECT_FALSE(Analyse(clip, 10, 9).usable);
}

TEST(SetMotionTest, ARollingCameraIsNotTakenForATranslatingOne) {
  // The set turns about the image centre by 2 degrees per frame: no single epipole explains it.
  const cv::Mat set = Surface(kWidth, kHeight, 21);
  const cv::Point2f centre(0.5F * kWidth, 0.5F * kHeight);
  cv::Mat turned;
  cv::warpAffine(set, turned, cv::getRotationMatrix2D(centre, 2.0, 1.0), set.size(),
                 cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const cv::Mat gray = Gray(turned);
  const cv::Mat other = Gray(set);
  const SetMotionParams params;
  const SetMotion motion =
      AnalyseSetMotion(gray, other, MeasureSetTexture(gray, params),
                       BackwardFlow(gray, other, FlowQuality::kAccurate), params);
  EXPECT_FALSE(motion.usable);
  EXPECT_LT(motion.inlier_fraction, params.min_inlier_fraction);
  EXPECT_EQ(motion.reason,
            "the set does not move as under a camera that translates without turning");
}

TEST(SetMotionTest, AComponentMovingLikeTheSetIsRemovedAndTheSubjectKept) {
  const TrackingClip clip = MakeTrackingClip();
  const SetMotion motion = Analyse(clip, 10, 9);
  ASSERT_TRUE(motion.usable) << motion.reason;
  cv::Mat prop;
  cv::erode(clip.prop[10], prop, cv::Mat(), cv::Point(-1, -1), 2);
  const cv::Mat mask = clip.truth[10] | prop;
  const cv::Mat kept = RemoveSetComponents(mask, motion);
  EXPECT_EQ(cv::countNonZero(kept & prop), 0);
  EXPECT_EQ(cv::countNonZero(kept & clip.truth[10]), cv::countNonZero(clip.truth[10]));
  // Not usable: the mask as it is.
  EXPECT_EQ(cv::countNonZero(RemoveSetComponents(mask, SetMotion{}) != mask), 0);
  // The subject carried into the frame keeps the subject (and the prop still goes); a prop that
  // the carried mask continues is kept, whatever its motion, when it is what was being tracked.
  const cv::Mat with_subject = RemoveSetComponents(mask, motion, clip.truth[10]);
  EXPECT_EQ(cv::countNonZero(with_subject & prop), 0);
  EXPECT_EQ(cv::countNonZero(with_subject & clip.truth[10]), cv::countNonZero(clip.truth[10]));
  const cv::Mat with_prop = RemoveSetComponents(mask, motion, prop);
  EXPECT_EQ(cv::countNonZero(with_prop & prop), cv::countNonZero(prop));
  // A cold start's rule keeps the subject and drops the prop too.
  const cv::Mat cold = KeepSubjectMotionComponents(mask, motion);
  EXPECT_EQ(cv::countNonZero(cold & prop), 0);
  EXPECT_EQ(cv::countNonZero(cold & clip.truth[10]), cv::countNonZero(clip.truth[10]));
}

TEST(SetMotionTest, AColdStartBeginsOnlyOnWhatMovesAsTheSubject) {
  // What RemoveSetComponents cannot drop: a component whose motion was not judged at all
  // (stripes along the camera's motion). Three squares of 100 px: subject evidence on 10 of the
  // first's pixels (kept: above the 5 % share), on 4 of the second's (dropped), none judged on the
  // third (dropped).
  SetMotion made;
  made.usable = true;
  made.foreground_probability = cv::Mat(60, 60, CV_32FC1, cv::Scalar(0.5F));
  made.judged = cv::Mat::zeros(60, 60, CV_8UC1);
  made.moves_like_set = cv::Mat::zeros(60, 60, CV_8UC1);
  cv::Mat mask = cv::Mat::zeros(60, 60, CV_8UC1);
  const cv::Rect first(2, 2, 10, 10);
  const cv::Rect second(20, 2, 10, 10);
  const cv::Rect third(40, 2, 10, 10);
  for (const cv::Rect& r : {first, second, third}) mask(r).setTo(255);
  made.judged(first).setTo(1);
  made.foreground_probability(first).setTo(0.1F);
  made.foreground_probability(cv::Rect(2, 2, 10, 1)).setTo(0.9F);
  made.judged(second).setTo(1);
  made.foreground_probability(second).setTo(0.1F);
  made.foreground_probability(cv::Rect(20, 2, 4, 1)).setTo(0.9F);
  const cv::Mat out = KeepSubjectMotionComponents(mask, made);
  EXPECT_EQ(cv::countNonZero(out(first)), 100);
  EXPECT_EQ(cv::countNonZero(out(second)), 0);
  EXPECT_EQ(cv::countNonZero(out(third)), 0);
  // RemoveSetComponents keeps the third: nothing of it was judged.
  EXPECT_EQ(cv::countNonZero(RemoveSetComponents(mask, made)(third)), 100);
  // Not usable: the mask as it is.
  EXPECT_EQ(cv::countNonZero(KeepSubjectMotionComponents(mask, SetMotion{}) != mask), 0);
}

TEST(SetMotionTest, AFlowOnePeriodOffOnAPeriodicWallIsNotTakenForTheSubject) {
  // A wall of period 8 px (in x; 6 px in y) slides 2 px per frame under a sideways camera; a
  // randomly textured subject stays where the camera follows it. The flow is given: the wall's
  // +2 px, except a band of the wall's top rows locked one period off (-6 px, a perfect match, as
  // DIS gives where its pyramid mixes in a still sky) and the subject's 0.
  constexpr int kPeriodX = 8;
  constexpr int kPeriodY = 6;
  constexpr float kShift = 2.0F;
  constexpr double kMinSubjectProbability = 0.75;
  constexpr double kMinJudgedShare = 0.6;
  constexpr double kMaxBandJudgedShare = 0.05;
  const auto wall = [&](int t) {
    cv::Mat f(kHeight, kWidth, CV_8UC1);
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        const double x = c + kShift * t;
        f.at<std::uint8_t>(r, c) =
            cv::saturate_cast<std::uint8_t>(128.0 + 50.0 * std::sin(2.0 * CV_PI * x / kPeriodX) +
                                            50.0 * std::sin(2.0 * CV_PI * r / kPeriodY));
      }
    }
    return f;
  };
  cv::Mat subject = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  cv::circle(subject, kSubjectCentre, kSubjectRadius, cv::Scalar(255), cv::FILLED);
  cv::Mat subject_texture;
  cv::cvtColor(Surface(kWidth, kHeight, 21), subject_texture, cv::COLOR_BGR2GRAY);
  cv::Mat gray = wall(1);
  cv::Mat previous = wall(0);
  subject_texture.copyTo(gray, subject);
  subject_texture.copyTo(previous, subject);
  const cv::Rect band(0, 4, kWidth, 10);
  cv::Mat flow(kHeight, kWidth, CV_32FC2, cv::Scalar(kShift, 0.0F));
  flow(band).setTo(cv::Scalar(kShift - kPeriodX, 0.0F));
  flow.setTo(cv::Scalar(0.0F, 0.0F), subject);

  const auto analyse = [&](const SetMotionParams& params) {
    return AnalyseSetMotion(gray, previous, MeasureSetTexture(gray, params), flow, params);
  };
  cv::Mat band_mask = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  band_mask(cv::Rect(band.x + 2, band.y + 2, band.width - 4, band.height - 4)).setTo(255);
  cv::Mat interior;
  cv::erode(subject, interior, cv::Mat(), cv::Point(-1, -1), 3);

  const SetMotion motion = analyse(SetMotionParams{});
  ASSERT_TRUE(motion.usable) << motion.reason;
  EXPECT_LE(JudgedShare(motion, band_mask), kMaxBandJudgedShare);
  EXPECT_GE(JudgedShare(motion, interior), kMinJudgedShare);
  EXPECT_GE(MeanOver(motion.foreground_probability, interior & (motion.judged != 0)),
            kMinSubjectProbability);
  // Without the test the band is taken for the subject.
  SetMotionParams never;
  never.alias_margin = -1.0;
  const SetMotion fooled = analyse(never);
  ASSERT_TRUE(fooled.usable) << fooled.reason;
  EXPECT_GE(JudgedShare(fooled, band_mask), kMinJudgedShare);
  EXPECT_GE(MeanOver(fooled.foreground_probability, band_mask & (fooled.judged != 0)),
            kMinSubjectProbability);
}

TEST(SetMotionTest, APartThatSplitFromTheSubjectComesBackWhenItMovesAsTheSubject) {
  // A 60x60 frame; the selected subject is A. B lies near A with subject evidence on 40 % of it
  // (admitted), C near A with 10 % (not), D far from A with 100 % (not), E near A, all subject
  // evidence, but smaller than min_px (not).
  constexpr int kMinPx = 8;
  SetMotion made;
  made.usable = true;
  made.foreground_probability = cv::Mat(60, 60, CV_32FC1, cv::Scalar(0.5F));
  made.judged = cv::Mat::zeros(60, 60, CV_8UC1);
  made.moves_like_set = cv::Mat::zeros(60, 60, CV_8UC1);
  const cv::Rect a(10, 10, 10, 10);
  const cv::Rect b(22, 10, 4, 10);  // 40 px, 16 with subject evidence
  const cv::Rect c(10, 22, 10, 4);  // 40 px, 4 with subject evidence
  const cv::Rect d(50, 50, 6, 6);   // far: A's box grown by half its size reaches x, y = 24
  const cv::Rect e(4, 10, 2, 2);    // 4 px
  cv::Mat candidates = cv::Mat::zeros(60, 60, CV_8UC1);
  for (const cv::Rect& r : {a, b, c, d, e}) candidates(r).setTo(255);
  cv::Mat selected = cv::Mat::zeros(60, 60, CV_8UC1);
  selected(a).setTo(255);
  made.judged.setTo(1, candidates);
  made.foreground_probability.setTo(0.1F, candidates);
  made.foreground_probability(cv::Rect(22, 10, 4, 4)).setTo(0.9F);
  made.foreground_probability(cv::Rect(10, 22, 4, 1)).setTo(0.9F);
  made.foreground_probability(d).setTo(0.9F);
  made.foreground_probability(e).setTo(0.9F);
  const cv::Mat admitted = AdmitSubjectMotionComponents(candidates, selected, made, kMinPx);
  EXPECT_EQ(cv::countNonZero(admitted(b)), b.area());
  EXPECT_EQ(cv::countNonZero(admitted), b.area());  // not A (already selected), C, D or E
  // Nothing selected, or no usable motion: nothing admitted.
  EXPECT_EQ(cv::countNonZero(AdmitSubjectMotionComponents(
                candidates, cv::Mat::zeros(60, 60, CV_8UC1), made, kMinPx)),
            0);
  EXPECT_EQ(
      cv::countNonZero(AdmitSubjectMotionComponents(candidates, selected, SetMotion{}, kMinPx)), 0);
}

TEST(SetMotionTest, AStillPartOfTheSubjectThatItsColourCallsSubjectStays) {
  // A 60x60 frame; the selected subject is the torso T (10x10 px). The colour strongly calls T
  // and, one at a time, a part joined to it the subject: a leg below it that moves like the set
  // (a planted leg: kept), the same leg barely moving like the set (not kept), a cloud beside it
  // that the motion cannot judge (not kept), a box that moves like the set but reaches beyond T's
  // box grown by half its size (not kept); a poster that moves like the set away from T (not kept).
  constexpr double kMinProbability = 0.9;
  constexpr double kMinSetShare = 0.2;
  constexpr float kStrong = 0.95F;
  constexpr float kWeak = 0.2F;
  const cv::Rect torso(20, 10, 10, 10);
  const cv::Rect leg(21, 20, 8, 5);     // 40 px: with T, 140 strong px, within y <= 24
  const cv::Rect cloud(30, 10, 6, 4);   // 24 px
  const cv::Rect box(16, 10, 4, 50);    // reaches y = 59, T's grown box ends at y = 24
  const cv::Rect poster(50, 40, 6, 6);  // far
  cv::Mat selected = cv::Mat::zeros(60, 60, CV_8UC1);
  selected(torso).setTo(255);
  const auto motion_like_set = [](std::initializer_list<cv::Rect> like_set) {
    SetMotion made;
    made.usable = true;
    made.foreground_probability = cv::Mat(60, 60, CV_32FC1, cv::Scalar(0.5F));
    made.judged = cv::Mat::zeros(60, 60, CV_8UC1);
    made.moves_like_set = cv::Mat::zeros(60, 60, CV_8UC1);
    for (const cv::Rect& r : like_set) {
      made.moves_like_set(r).setTo(1);
      made.judged(r).setTo(1);
      made.foreground_probability(r).setTo(0.1F);
    }
    return made;
  };
  const auto color_of = [&](std::initializer_list<cv::Rect> strong) {
    cv::Mat color(60, 60, CV_32FC1, cv::Scalar(kWeak));
    for (const cv::Rect& r : strong) color(r).setTo(kStrong);
    return color;
  };
  const auto admitted = [&](const cv::Mat& color, const SetMotion& motion) {
    return AdmitStillSubjectParts(color, selected, motion, kMinProbability, kMinSetShare);
  };
  // The planted leg: 40 of 140 px move like the set.
  const cv::Mat with_leg = admitted(color_of({torso, leg}), motion_like_set({leg}));
  EXPECT_EQ(cv::countNonZero(with_leg(leg)), leg.area());
  EXPECT_EQ(cv::countNonZero(with_leg), torso.area() + leg.area());
  // The leg barely moving like the set: 8 of 140 px.
  EXPECT_EQ(
      cv::countNonZero(admitted(color_of({torso, leg}), motion_like_set({cv::Rect(21, 24, 8, 1)}))),
      0);
  // The cloud: no motion judged on it.
  EXPECT_EQ(cv::countNonZero(admitted(color_of({torso, cloud}), motion_like_set({}))), 0);
  // The box: out of reach.
  EXPECT_EQ(cv::countNonZero(admitted(color_of({torso, box}), motion_like_set({box}))), 0);
  // The poster: not touching the subject.
  EXPECT_EQ(cv::countNonZero(admitted(color_of({poster}), motion_like_set({poster}))), 0);
  // Nothing selected, or no usable motion: nothing admitted.
  EXPECT_EQ(cv::countNonZero(
                AdmitStillSubjectParts(color_of({torso, leg}), cv::Mat::zeros(60, 60, CV_8UC1),
                                       motion_like_set({leg}), kMinProbability, kMinSetShare)),
            0);
  EXPECT_EQ(cv::countNonZero(admitted(color_of({torso, leg}), SetMotion{})), 0);
}

TEST(SetMotionTest, AFastPartOfTheSubjectJoinedToItByItsColourComesBack) {
  // A 60x60 frame; the selected subject is the body B (10x10 px), a candidate beside it is the
  // wing W, which the carried mask missed. One at a time: W joined to B by a gap the colour calls
  // subject 0.6 (admitted), the same W behind a gap the colour calls set, 0.1 (a poster on the
  // wall: not), W with a weak mean colour (not), W moving like the set on 3/4 of it (not) and on
  // 1/4 (admitted), and W far from B though joined to it (not; admitted when the carried mask's
  // box reaches it).
  constexpr double kMinMean = 0.8;
  constexpr double kBridge = 0.5;
  constexpr double kMaxSetShare = 0.5;
  constexpr float kStrong = 0.95F;
  constexpr float kGapSubject = 0.6F;
  constexpr float kSet = 0.1F;
  const cv::Rect body(10, 20, 10, 10);  // grown by half its size: x 5 .. 24
  const cv::Rect wing(22, 16, 6, 8);    // 48 px, meets the grown box
  const cv::Rect gap(20, 16, 2, 14);
  const cv::Rect far_wing(40, 16, 6, 8);
  const cv::Rect long_gap(20, 16, 20, 14);
  cv::Mat selected = cv::Mat::zeros(60, 60, CV_8UC1);
  selected(body).setTo(255);
  const auto candidates_of = [&](const cv::Rect& part) {
    cv::Mat candidates = selected.clone();
    candidates(part).setTo(255);
    return candidates;
  };
  const auto color_of = [&](const cv::Rect& part, float part_color, const cv::Rect& between,
                            float between_color) {
    cv::Mat color(60, 60, CV_32FC1, cv::Scalar(kSet));
    color(between).setTo(between_color);
    color(body).setTo(kStrong);
    color(part).setTo(part_color);
    return color;
  };
  const auto motion_like_set = [](const cv::Rect& judged, const cv::Rect& like_set) {
    SetMotion made;
    made.usable = true;
    made.foreground_probability = cv::Mat(60, 60, CV_32FC1, cv::Scalar(0.5F));
    made.judged = cv::Mat::zeros(60, 60, CV_8UC1);
    made.moves_like_set = cv::Mat::zeros(60, 60, CV_8UC1);
    made.judged(judged).setTo(1);
    made.moves_like_set(like_set).setTo(1);
    return made;
  };
  const SetMotion unjudged = motion_like_set(cv::Rect(), cv::Rect());
  const auto admitted = [&](const cv::Rect& part, const cv::Mat& color, const SetMotion& motion,
                            const cv::Mat& predicted = {}) {
    return AdmitSubjectColorComponents(candidates_of(part), selected, predicted, color, motion,
                                       kMinMean, kBridge, kMaxSetShare);
  };
  // Joined by the subject's colour.
  const cv::Mat joined = admitted(wing, color_of(wing, kStrong, gap, kGapSubject), unjudged);
  EXPECT_EQ(cv::countNonZero(joined(wing)), wing.area());
  EXPECT_EQ(cv::countNonZero(joined), wing.area());  // not the body, already selected
  // Behind the set's colour.
  EXPECT_EQ(cv::countNonZero(admitted(wing, color_of(wing, kStrong, gap, kSet), unjudged)), 0);
  // A weak mean colour.
  EXPECT_EQ(
      cv::countNonZero(admitted(wing, color_of(wing, kGapSubject, gap, kGapSubject), unjudged)), 0);
  // Moving like the set on 36 of 48 judged px, then on 12.
  const cv::Mat color = color_of(wing, kStrong, gap, kGapSubject);
  EXPECT_EQ(cv::countNonZero(admitted(wing, color, motion_like_set(wing, cv::Rect(22, 16, 6, 6)))),
            0);
  EXPECT_EQ(cv::countNonZero(admitted(wing, color, motion_like_set(wing, cv::Rect(22, 16, 6, 2)))),
            wing.area());
  // Far from the body, out of its grown box; within the carried mask's.
  const cv::Mat far_color = color_of(far_wing, kStrong, long_gap, kGapSubject);
  EXPECT_EQ(cv::countNonZero(admitted(far_wing, far_color, unjudged)), 0);
  cv::Mat predicted = cv::Mat::zeros(60, 60, CV_8UC1);
  predicted(cv::Rect(30, 20, 10, 10)).setTo(255);
  EXPECT_EQ(cv::countNonZero(admitted(far_wing, far_color, unjudged, predicted)), far_wing.area());
  // Nothing selected, or no usable motion: nothing admitted.
  EXPECT_EQ(cv::countNonZero(AdmitSubjectColorComponents(
                candidates_of(wing), cv::Mat::zeros(60, 60, CV_8UC1), {}, color, unjudged)),
            0);
  EXPECT_EQ(cv::countNonZero(admitted(wing, color, SetMotion{})), 0);
}

// Made-up motions of a 1x4 frame: pixel 0 subject on both sides, 1 subject behind and set ahead,
// 2 subject behind and not judged ahead, 3 set on both sides.
SetMotion MadeMotion(const std::vector<float>& probability, const std::vector<int>& like_set,
                     const std::vector<int>& judged) {
  SetMotion m;
  m.usable = true;
  m.median_set_flow_px = 2.0;
  m.foreground_probability = cv::Mat(probability, true).reshape(1, 1);
  m.moves_like_set =
      cv::Mat(std::vector<std::uint8_t>(like_set.begin(), like_set.end()), true).reshape(1, 1);
  m.judged = cv::Mat(std::vector<std::uint8_t>(judged.begin(), judged.end()), true).reshape(1, 1);
  return m;
}

TEST(SetMotionTest, TheMotionsOnBothSidesOfAFrameAreCombinedInLogOdds) {
  constexpr float kTolerance = 1e-5F;
  const SetMotion behind = MadeMotion({0.9F, 0.9F, 0.9F, 0.1F}, {0, 0, 0, 1}, {1, 1, 1, 1});
  SetMotion ahead = MadeMotion({0.9F, 0.1F, 0.5F, 0.1F}, {0, 1, 0, 1}, {1, 1, 0, 1});
  ahead.median_set_flow_px = 4.0;
  const SetMotion both = CombineSetMotions(behind, ahead);
  ASSERT_TRUE(both.usable);
  const auto p = [&](int c) { return both.foreground_probability.at<float>(0, c); };
  EXPECT_NEAR(p(0), 0.9F, kTolerance);   // agreeing evidence stays
  EXPECT_NEAR(p(1), 0.5F, kTolerance);   // contradicting evidence cancels
  EXPECT_NEAR(p(2), 0.75F, kTolerance);  // one side alone: half its log-odds (3 : 1)
  EXPECT_NEAR(p(3), 0.1F, kTolerance);
  // Like the set where both sides say so, judged where either was.
  EXPECT_EQ(both.moves_like_set.at<std::uint8_t>(0, 1), 0);
  EXPECT_EQ(both.moves_like_set.at<std::uint8_t>(0, 3), 1);
  EXPECT_EQ(both.judged.at<std::uint8_t>(0, 2), 1);
  EXPECT_DOUBLE_EQ(both.median_set_flow_px, 3.0);
  // One side not usable (the first or last frame of a pass, a side where the set barely moves):
  // the other as it is.
  SetMotion off;
  off.reason = "the set barely moves";
  EXPECT_NEAR(CombineSetMotions(off, ahead).foreground_probability.at<float>(0, 1), 0.1F,
              kTolerance);
  EXPECT_NEAR(CombineSetMotions(behind, off).foreground_probability.at<float>(0, 1), 0.9F,
              kTolerance);
  const SetMotion neither = CombineSetMotions(off, SetMotion{});
  EXPECT_FALSE(neither.usable);
  EXPECT_EQ(neither.reason, "the set barely moves");
}

TEST(SetMotionTest, TheClassicalBackendFollowsTheSubjectUnderATrackingCamera) {
  // Measured 0.86 on this clip (colour alone 0.08). With the set's motion measured against the
  // frame behind alone it was 0.98, and 0.69, 0.97 and 0.89 with three other seeds of the same
  // textures (colour alone 0.08 to 0.10); against both sides (CombineSetMotions) a strip of the
  // set beside the subject, judged on one side only, joins the mask from frame 10 on and grows
  // (0.90 -> 0.68 by the last frame), while the studio's cluttered clips gain.
  constexpr double kMinMeanIou = 0.55;
  constexpr double kMinGainOverColourAlone = 4.0;
  const TrackingClip clip = MakeTrackingClip();
  Video video(kWidth, kHeight, 16.0);
  MaskSequence truth(kWidth, kHeight);
  for (int t = 0; t < kFrames; ++t) {
    ASSERT_TRUE(video.AppendFrame(clip.frames[static_cast<std::size_t>(t)]));
    ASSERT_TRUE(truth.AppendMask(clip.truth[static_cast<std::size_t>(t)]));
  }
  auto result = SegmentClassical(video, ClassicalParams{}, "");
  ASSERT_TRUE(result) << result.error().message;
  const auto scores = ScoreSegmentation(result->masks, truth);
  ASSERT_TRUE(scores) << scores.error().message;
  EXPECT_GE(scores->mean_iou, kMinMeanIou);
  bool said = false;
  for (const auto& d : result->diagnostics) {
    said |= d.code == "segment.set-motion" &&
            d.message.find("told the subject from it in 24 of 24 frames") != std::string::npos;
  }
  EXPECT_TRUE(said);

  ClassicalParams without;
  without.motion_weight = 0.0;
  auto colour_only = SegmentClassical(video, without, "");
  const double colour_iou =
      colour_only ? ScoreSegmentation(colour_only->masks, truth)->mean_iou : 0.0;
  std::cout << "mean IoU with the set's motion " << scores->mean_iou << ", colour alone "
            << colour_iou << "\n";
  EXPECT_GT(scores->mean_iou, kMinGainOverColourAlone * colour_iou);
}

// The tracking clip under a sky at infinity: its top rows keep their pixels while the set slides
// below them, and the sky has clouds of the followed subject's yellow. Both the sky and the subject
// keep up with the camera, so the set's motion cannot tell the clouds from the subject, nor can
// the colour model; the background plate can: the sky keeps its colours, the subject does not
// quite (its texture is drawn anew every frame here, as a real subject flaps or strides).
// Measured: 0 mask pixels in the sky and mean IoU 0.89; without the sky (sky_support above 1)
// the clouds join the mask from the first frame on (1,072 px) and the mean IoU is 0.42.
TEST(SetMotionTest, TheClassicalBackendTakesTheSkyAtInfinityAsBackground) {
  constexpr int kSkyRows = 26;
  // Mask pixels allowed in the sky (of its clouds' ~1,000 px) and the bound on the subject.
  constexpr int kMaxSkyPixels = 40;
  constexpr double kMinMeanIou = 0.55;
  TrackingClip clip = MakeTrackingClip();
  cv::Mat sky(kSkyRows, kWidth, CV_8UC3, cv::Scalar(230, 190, 160));  // pale blue
  for (int k = 0; k < 2; ++k) {  // two clouds, each two thirds of the subject's area
    cv::ellipse(sky, cv::Point(kWidth / 2 + (2 * k - 1) * 50, 13), cv::Size(22, 7), 0.0, 0.0, 360.0,
                cv::Scalar(30, 200, 230), cv::FILLED);
  }
  Rng rng(21);
  Video video(kWidth, kHeight, 16.0);
  MaskSequence truth(kWidth, kHeight);
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat& f = clip.frames[static_cast<std::size_t>(t)];
    sky.copyTo(f.rowRange(0, kSkyRows));
    // The subject's texture changes from frame to frame.
    const cv::Mat& mask = clip.truth[static_cast<std::size_t>(t)];
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        if (mask.at<std::uint8_t>(r, c) == 0) continue;
        auto& px = f.at<cv::Vec3b>(r, c);
        for (int ch = 0; ch < 3; ++ch) {
          px[ch] =
              cv::saturate_cast<std::uint8_t>(px[ch] + static_cast<int>(rng.UniformInt(41)) - 20);
        }
      }
    }
    ASSERT_TRUE(video.AppendFrame(f));
    ASSERT_TRUE(truth.AppendMask(mask));
  }
  auto result = SegmentClassical(video, ClassicalParams{}, "");
  ASSERT_TRUE(result) << result.error().message;
  bool said = false;
  for (const auto& d : result->diagnostics) {
    said |= d.code == "segment.sky" && d.message.find("the sky at infinity") != std::string::npos;
  }
  EXPECT_TRUE(said);
  int in_sky = 0;
  for (int t = 0; t < kFrames; ++t) {
    in_sky = std::max(in_sky, cv::countNonZero(result->masks.Frame(t).rowRange(0, kSkyRows)));
  }
  EXPECT_LE(in_sky, kMaxSkyPixels);
  const auto scores = ScoreSegmentation(result->masks, truth);
  ASSERT_TRUE(scores) << scores.error().message;
  EXPECT_GE(scores->mean_iou, kMinMeanIou);
  std::cout << "most mask pixels in the sky " << in_sky << ", mean IoU " << scores->mean_iou
            << "\n";
}

}  // namespace
}  // namespace swan::segment
