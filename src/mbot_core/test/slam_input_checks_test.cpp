#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mbot_core/slam/input_checks.h"

namespace mbot::slam {
namespace {

constexpr double kNow = 100.0;
constexpr double kInc = 1.0 / (8.0 * 360.0);  // 8 Hz, 360 rays

ScanAdmission admit(double stamp, size_t n = 360, double inc = kInc, double scan_time = 0.125,
                    double previous = 0.0) {
  return admitScan(ScanAdmissionOptions{}, stamp, n, inc, scan_time, kNow, previous);
}

TEST(ScanAdmission, NormalScanAccepted) {
  EXPECT_TRUE(admit(kNow - 0.1).accepted());
  EXPECT_TRUE(admit(kNow - 0.1, 360, -kInc).accepted());     // reversed sweep
  EXPECT_TRUE(admit(kNow - 0.1, 360, 0.0, 0.0).accepted());  // timing unknown
  EXPECT_TRUE(admit(kNow - 0.1, 1).accepted());
}

TEST(ScanAdmission, StampZeroNegativeOrNotFinite) {
  for (double s : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const ScanAdmission a = admit(s);
    EXPECT_EQ(a.verdict, ScanVerdict::kBadStamp) << s;
    EXPECT_NE(a.reason.find("header.stamp"), std::string::npos) << a.reason;
  }
}

TEST(ScanAdmission, FutureBoundary) {
  EXPECT_TRUE(admit(kNow + 0.5).accepted());
  const ScanAdmission a = admit(kNow + 0.5001);
  EXPECT_EQ(a.verdict, ScanVerdict::kFuture);
  EXPECT_NE(a.reason.find("ahead of now"), std::string::npos) << a.reason;
  EXPECT_EQ(admit(kNow + 3600.0).verdict, ScanVerdict::kFuture);
}

TEST(ScanAdmission, AgeBoundary) {
  EXPECT_TRUE(admit(kNow - 2.0).accepted());
  EXPECT_EQ(admit(kNow - 2.0001).verdict, ScanVerdict::kTooOld);
  EXPECT_EQ(admit(1e-9).verdict, ScanVerdict::kTooOld);
}

TEST(ScanAdmission, NotFiniteNowSkipsTheClockRules) {
  // Offline tools with no clock pass NaN: only the scan's own fields are checked.
  const ScanAdmission a = admitScan(ScanAdmissionOptions{}, 5.0, 360, kInc, 0.125, std::nan(""), 0);
  EXPECT_TRUE(a.accepted()) << a.reason;
}

TEST(ScanAdmission, MonotonicStamps) {
  EXPECT_TRUE(admit(kNow - 0.1, 360, kInc, 0.125, kNow - 0.2).accepted());
  EXPECT_EQ(admit(kNow - 0.1, 360, kInc, 0.125, kNow - 0.1).verdict, ScanVerdict::kNotMonotonic);
  EXPECT_EQ(admit(kNow - 0.3, 360, kInc, 0.125, kNow - 0.2).verdict, ScanVerdict::kNotMonotonic);
}

TEST(ScanAdmission, SweepBoundedByScanTimeAndAbsolute) {
  // scan_time 0.125 s: sweep up to 0.25 s.
  const double inc_limit = 0.25 / 359.0;
  EXPECT_TRUE(admit(kNow - 0.5, 360, inc_limit * 0.999999).accepted());
  EXPECT_EQ(admit(kNow - 0.5, 360, inc_limit * 1.0001).verdict, ScanVerdict::kBadTiming);
  // No scan_time: the absolute 1 s bound.
  EXPECT_TRUE(admit(kNow - 0.5, 360, 0.999 / 359.0, 0.0).accepted());
  EXPECT_EQ(admit(kNow - 0.5, 360, 1.001 / 359.0, 0.0).verdict, ScanVerdict::kBadTiming);
  // time_increment 1e6 s (the stalling scan of the issue).
  const ScanAdmission a = admit(kNow - 0.1, 360, 1e6);
  EXPECT_EQ(a.verdict, ScanVerdict::kBadTiming);
  EXPECT_NE(a.reason.find("time_increment"), std::string::npos) << a.reason;
  EXPECT_EQ(admit(kNow - 0.1, 360, -1e6).verdict, ScanVerdict::kBadTiming);
  EXPECT_EQ(admit(kNow - 0.1, 360, std::nan("")).verdict, ScanVerdict::kBadTiming);
  EXPECT_EQ(admit(kNow - 0.1, 360, kInc, -0.1).verdict, ScanVerdict::kBadTiming);
  EXPECT_EQ(admit(kNow - 0.1, 360, kInc, std::nan("")).verdict, ScanVerdict::kBadTiming);
}

TEST(ScanAdmission, RayCount) {
  EXPECT_EQ(admit(kNow - 0.1, 0).verdict, ScanVerdict::kBadSize);
  EXPECT_TRUE(admit(kNow - 0.1, 8192, 0.0).accepted());
  const ScanAdmission a = admit(kNow - 0.1, 8193, 0.0);
  EXPECT_EQ(a.verdict, ScanVerdict::kBadSize);
  EXPECT_NE(a.reason.find("8193"), std::string::npos) << a.reason;
  // 100 000 rays x 1e-4 s: refused for its size before its 10 s sweep.
  EXPECT_EQ(admit(kNow - 0.1, 100000, 1e-4).verdict, ScanVerdict::kBadSize);
}

TEST(ScanAdmission, OptionsValidation) {
  EXPECT_EQ(ScanAdmissionOptions{}.validate(), "");
  ScanAdmissionOptions o;
  o.max_age_s = 0.0;
  EXPECT_NE(o.validate("p.").find("p.max_age_s"), std::string::npos);
  o = ScanAdmissionOptions{};
  o.max_sweep_scan_time_ratio = 0.5;
  EXPECT_NE(o.validate().find("max_sweep_scan_time_ratio"), std::string::npos);
  o = ScanAdmissionOptions{};
  o.max_rays = 0;
  EXPECT_NE(o.validate().find("max_rays"), std::string::npos);
  o = ScanAdmissionOptions{};
  o.max_future_s = std::nan("");
  EXPECT_NE(o.validate().find("max_future_s"), std::string::npos);
}

TEST(ClockWatch, OnlyARealJumpBackCounts) {
  ClockWatch w(1.0);
  EXPECT_FALSE(w.jumpedBack(10.0));
  EXPECT_FALSE(w.jumpedBack(9.5));  // within the tolerance
  EXPECT_FALSE(w.jumpedBack(9.0));  // exactly the tolerance below the latest (10)
  EXPECT_FALSE(w.jumpedBack(20.0));
  EXPECT_TRUE(w.jumpedBack(18.9));   // a looped bag
  EXPECT_FALSE(w.jumpedBack(19.0));  // and from there on again
  EXPECT_FALSE(w.jumpedBack(std::nan("")));
  EXPECT_FALSE(w.jumpedBack(18.5));
}

TEST(OdometryJump, NormalMotionIsNotAJump) {
  const OdometryJumpOptions o;
  std::string why;
  EXPECT_FALSE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.125, {0.1, 0.0, 0.5}, &why)) << why;
  EXPECT_FALSE(isOdometryJump(o, 1.0, {0, 0, 3.1}, 1.125, {0, 0, -3.1}, &why)) << why;  // wraps
  // The boundary: speed * dt + margin exactly.
  EXPECT_FALSE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.1, {0.2, 0.0, 0.0}, &why)) << why;
  EXPECT_FALSE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.1, {0.0, 0.0, 1.3}, &why)) << why;
}

TEST(OdometryJump, RestartedOdometryIsAJump) {
  const OdometryJumpOptions o;
  std::string why;
  // The odometry node restarted: its frame is back at 0 while the robot was 1.07 m out.
  EXPECT_TRUE(isOdometryJump(o, 1.0, {1.0, 0.4, 2.0}, 1.125, {0, 0, 0}, &why));
  EXPECT_NE(why.find("odometry moved"), std::string::npos) << why;
  EXPECT_TRUE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.1, {0.2001, 0.0, 0.0}, &why));
  EXPECT_TRUE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.1, {0.0, 0.0, 1.3001}, &why));
  EXPECT_TRUE(isOdometryJump(o, 1.0, {0, 0, 0}, 1.1, {std::nan(""), 0.0, 0.0}, &why));
  EXPECT_TRUE(isOdometryJump(o, std::nan(""), {0, 0, 0}, 1.1, {0, 0, 0}, &why));
  EXPECT_EQ(OdometryJumpOptions{}.validate(), "");
  OdometryJumpOptions bad;
  bad.max_speed_m_s = 0.0;
  EXPECT_NE(bad.validate("x.").find("x.max_speed_m_s"), std::string::npos);
}

TEST(OdometryWatch, SilencesBackwardTimeAndJumpsAreDiscontinuities) {
  OdometryWatch w{OdometryJumpOptions{}};
  std::string why;
  EXPECT_FALSE(w.discontinuity(1.00, {0.0, 0.05, 1.57}, &why));
  EXPECT_FALSE(w.discontinuity(1.01, {0.0, 0.052, 1.57}, &why));
  EXPECT_FALSE(w.discontinuity(1.01, {0.0, 0.052, 1.57}, &why));        // the same sample again
  EXPECT_FALSE(w.discontinuity(1.20, {0.0, 0.12, 1.57}, &why)) << why;  // 0.19 s: below 0.2
  // The odometry node died and a new one started at its origin, only 0.12 m away but facing
  // east instead of north: the silence tells.
  EXPECT_TRUE(w.discontinuity(1.60, {0.0, 0.0, 0.0}, &why));
  EXPECT_NE(why.find("no odometry for 0.4"), std::string::npos) << why;
  EXPECT_NEAR(w.lastGapS(), 0.4, 1e-9);
  EXPECT_FALSE(w.discontinuity(1.61, {0.002, 0, 0}, &why));
  // No silence but a step no robot makes (odometry ~reset while far from its origin).
  EXPECT_TRUE(w.discontinuity(1.62, {1.0, 0.5, 0}, &why));
  EXPECT_NE(why.find("odometry moved"), std::string::npos) << why;
  // A late sample (0.125 s, as maze.bag has one at 109.18 -> 109.055 s) is no break, and the
  // stream goes on from the newest.
  EXPECT_FALSE(w.discontinuity(1.495, {1.0, 0.5, 0}, &why));
  EXPECT_FALSE(w.discontinuity(1.63, {1.002, 0.5, 0}, &why)) << why;
  EXPECT_TRUE(w.discontinuity(1.4, {1.0, 0.5, 0}, &why));  // 0.23 s back
  EXPECT_NE(why.find("went back"), std::string::npos) << why;
  EXPECT_FALSE(w.discontinuity(std::nan(""), {0, 0, 0}, &why));
  w.reset();
  EXPECT_FALSE(w.discontinuity(50.0, {7, 7, 0}, &why));
  OdometryJumpOptions bad;
  bad.max_gap_s = 0.0;
  EXPECT_NE(bad.validate().find("max_gap_s"), std::string::npos);
}

}  // namespace
}  // namespace mbot::slam
