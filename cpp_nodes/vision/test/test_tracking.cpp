// The whole pipeline on synthetic sequences: acquisition, tracking through an occlusion by a grey
// box, re-acquisition, leaving the image, the lost timeout, rescued colours and track_only.
#include <gtest/gtest.h>

#include <cmath>

#include "sar_vision/dp_pipeline.h"
#include "synthetic_scene.h"

namespace sar::vision {
namespace {

using testing::drawBox;
using testing::nadirCamera;
using testing::renderFloor;

const cv::Scalar kBlue(210, 70, 25), kYellow(30, 215, 230), kGrey(128, 128, 128);
constexpr double kTop = 0.1;  // [m] height of the persons

CameraView uavView() {
  CameraView v;
  v.intrinsics = Intrinsics::fromFov(320, 240, 1.0, 0.78);
  v.map_T_optical = nadirCamera(Eigen::Vector3d(0, 0, 3.0), 0.0);
  return v;
}

// Noise levels of these images: the report's Q = R = I would do, but converge slowly.
PipelineConfig tunedConfig() {
  PipelineConfig c;
  c.ekf.r_diag << 0.0004, 0.0004;
  c.ekf.q_diag_per_s << 1e-4, 1e-4, 0.05, 0.05, 0.2;
  return c;
}

std::unique_ptr<DpPipeline> uavPipeline() {
  return std::make_unique<DpPipeline>(tunedConfig(), std::make_unique<UavGeometry>(kTop));
}

const TrackReport* find(const FrameResult& r, const std::string& color) {
  for (const auto& t : r.tracks)
    if (t.color == color) return &t;
  return nullptr;
}

struct Person {
  Eigen::Vector2d xy;
  double yaw;
  cv::Scalar bgr;
};

cv::Mat render(const CameraView& view, const std::vector<Person>& persons, bool occluder,
               cv::RNG& rng) {
  cv::Mat img;
  renderFloor(img, view.intrinsics, rng, 8.0);
  for (const auto& p : persons) drawBox(img, view, p.xy, p.yaw, 0.3, 0.2, kTop, p.bgr);
  // A grey box 0.8 m (along y) x 0.6 m, 0.4 m high, centred at (0.3, 0.1).
  if (occluder) drawBox(img, view, Eigen::Vector2d(0.3, 0.1), 0.0, 0.6, 0.8, 0.4, kGrey);
  return img;
}

TEST(Tracking, ASmallerAreaThatPersistsIsAcceptedAgain) {
  // The person looks larger for a while (the UAV low over it), then smaller for good: the area
  // test rejects the first images after the change, and the track is visible again soon after,
  // not only once it is lost.
  const CameraView view = uavView();
  auto pipe = uavPipeline();
  cv::RNG rng(3);
  const Eigen::Vector2d at(0.2, 0.1);
  int first_after = -1;
  for (int frame = 0; frame < 80; ++frame) {
    const bool large = frame < 30;
    cv::Mat img;
    renderFloor(img, view.intrinsics, rng, 8.0);
    drawBox(img, view, at, 0.0, large ? 0.40 : 0.30, large ? 0.27 : 0.20, kTop, kBlue);
    const FrameResult r = pipe->process(img, frame * 0.05, view);
    const TrackReport* b = find(r, "blue");
    ASSERT_NE(b, nullptr) << frame;
    if (frame == 29) {
      EXPECT_TRUE(b->visible);
    }
    if (!large && b->visible && first_after < 0) first_after = frame;
    if (!large) {
      EXPECT_FALSE(b->lost) << frame;
    }
  }
  ASSERT_GE(first_after, 30);
  EXPECT_LE(first_after, 30 + 15) << "visible again only at frame " << first_after;
}

TEST(Tracking, ThroughAnOcclusionOutOfViewAndLost) {
  const CameraView view = uavView();
  auto pipe = uavPipeline();
  cv::RNG rng(1);
  const double dt = 0.05, speed = 0.5;
  int occluded_frames = 0, hidden_frames = 0, visible_after = 0, after_frames = 0, reacquired = -1;
  double max_err_before = 0, max_err_after = 0;
  bool seen_out_of_view = false;
  int frame = 0;
  // Line along -y at x = 0.3 from y = 1.2: behind the occluder (fully hidden for
  // y in [-0.15, 0.35]), then out of the image (|y| > 1.6) at t = 5.6 s.
  for (; frame < 150; ++frame) {
    const double t = frame * dt;
    const Eigen::Vector2d truth(0.3, 1.2 - speed * t);
    const cv::Mat img = render(view, {{truth, M_PI / 2, kBlue}}, true, rng);
    const FrameResult r = pipe->process(img, t, view);
    const TrackReport* b = find(r, "blue");
    if (frame == 0) {
      ASSERT_NE(b, nullptr);
      EXPECT_TRUE(b->fresh_detection);
      ASSERT_EQ(r.detections.size(), 1u);
    }
    ASSERT_NE(b, nullptr) << frame;
    const double err = (b->state.head<2>() - truth).norm();
    const bool hidden = truth.y() < 0.35 - 0.02 && truth.y() > -0.15 + 0.02;
    const bool clear = truth.y() > 0.65 || (truth.y() < -0.45 && truth.y() > -1.4);
    if (frame >= 5 && truth.y() > 0.65) {
      EXPECT_TRUE(b->visible) << frame;
      EXPECT_FALSE(b->occluded) << frame;
      max_err_before = std::max(max_err_before, err);
    }
    if (hidden) {
      ++hidden_frames;
      occluded_frames += b->occluded ? 1 : 0;
      EXPECT_FALSE(b->visible) << frame;
      EXPECT_LT(err, 0.3) << "dead reckoning at frame " << frame;
    }
    if (truth.y() < 0.35 && b->visible && reacquired < 0 && hidden_frames > 0) reacquired = frame;
    if (clear && truth.y() < -0.55) {
      ++after_frames;
      visible_after += (b->visible && !b->occluded) ? 1 : 0;
      max_err_after = std::max(max_err_after, err);
    }
    if (truth.y() < -1.6 - 0.3) {
      EXPECT_FALSE(b->visible) << frame;
      EXPECT_FALSE(b->occluded) << "out of view is not occlusion, frame " << frame;
      EXPECT_FALSE(b->lost);
      seen_out_of_view = true;
    }
  }
  EXPECT_GT(hidden_frames, 15);
  EXPECT_EQ(occluded_frames, hidden_frames);
  EXPECT_GT(reacquired, 0);
  EXPECT_EQ(visible_after, after_frames);
  EXPECT_LT(max_err_before, 0.05);
  EXPECT_LT(max_err_after, 0.08);
  EXPECT_TRUE(seen_out_of_view);

  // Nobody in view: the filter coasts until the lost timeout (12 s after the last measurement).
  double last_seen = -1;
  bool lost = false;
  for (; frame < 150 + 300 && !lost; ++frame) {
    const double t = frame * dt;
    const FrameResult r = pipe->process(render(view, {}, true, rng), t, view);
    const TrackReport* b = find(r, "blue");
    ASSERT_NE(b, nullptr);
    if (last_seen < 0) last_seen = t - b->seconds_since_seen;
    lost = b->lost;
    if (lost) {
      EXPECT_NEAR(b->seconds_since_seen, 12.0, dt + 1e-9);
    } else {
      EXPECT_LE(b->seconds_since_seen, 12.0 + 1e-9);
    }
  }
  EXPECT_TRUE(lost);
  // Back in view: a fresh detection starts a new track.
  const double t = frame * dt;
  const Eigen::Vector2d truth(-0.5, 0.5);
  const FrameResult r = pipe->process(render(view, {{truth, 0.3, kBlue}}, false, rng), t, view);
  const TrackReport* b = find(r, "blue");
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->fresh_detection);
  EXPECT_FALSE(b->lost);
  EXPECT_TRUE(b->visible);
  EXPECT_LT((b->state.head<2>() - truth).norm(), 0.05);
}

TEST(Tracking, TwoColoursOnACircleAndALine) {
  const CameraView view = uavView();
  auto pipe = uavPipeline();
  cv::RNG rng(2);
  const double dt = 1.0 / 15;
  double se_yellow = 0, se_blue = 0;
  int n = 0;
  for (int frame = 0; frame < 150; ++frame) {
    const double t = frame * dt;
    const double a = 0.6 * t;  // 0.6 rad/s on a 0.7 m circle
    const Eigen::Vector2d yellow(0.7 * std::cos(a), 0.7 * std::sin(a));
    const Eigen::Vector2d blue(-0.8 + 0.1 * t, -1.0 + 0.15 * t);
    const cv::Mat img =
        render(view, {{yellow, a + M_PI / 2, kYellow}, {blue, 0.9, kBlue}}, false, rng);
    const FrameResult r = pipe->process(img, t, view);
    const TrackReport* y = find(r, "yellow");
    const TrackReport* b = find(r, "blue");
    ASSERT_NE(y, nullptr);
    ASSERT_NE(b, nullptr);
    EXPECT_TRUE(y->visible);
    EXPECT_TRUE(b->visible);
    if (frame >= 30) {
      se_yellow += (y->state.head<2>() - yellow).squaredNorm();
      se_blue += (b->state.head<2>() - blue).squaredNorm();
      ++n;
    }
    if (frame > 0) {
      EXPECT_FALSE(r.ran_detection) << "both tracked: no detection pass, frame " << frame;
    }
  }
  EXPECT_LT(std::sqrt(se_yellow / n), 0.04);
  EXPECT_LT(std::sqrt(se_blue / n), 0.04);
}

TEST(Tracking, RescuedColoursAndTrackOnly) {
  const CameraView view = uavView();
  auto pipe = uavPipeline();
  cv::RNG rng(3);
  const std::vector<Person> both = {{{0.5, 0.5}, 0, kYellow}, {{-0.5, -0.5}, 0, kBlue}};
  double t = 0;
  auto step = [&] {
    t += 0.1;
    return pipe->process(render(view, both, false, rng), t, view);
  };
  FrameResult r = step();
  EXPECT_EQ(r.tracks.size(), 2u);
  EXPECT_TRUE(pipe->setTrackOnly("yellow"));
  r = step();
  ASSERT_EQ(r.tracks.size(), 1u);
  EXPECT_EQ(r.tracks[0].color, "yellow");
  EXPECT_FALSE(pipe->setTrackOnly("green"));
  EXPECT_TRUE(pipe->setTrackOnly(""));
  r = step();
  EXPECT_EQ(r.tracks.size(), 2u);
  EXPECT_TRUE(pipe->markRescued("blue"));
  EXPECT_FALSE(pipe->markRescued("green"));
  for (int i = 0; i < 3; ++i) {
    r = step();
    ASSERT_EQ(r.tracks.size(), 1u);
    EXPECT_EQ(r.tracks[0].color, "yellow");
  }
  EXPECT_FALSE(pipe->isActive("blue"));
  EXPECT_TRUE(pipe->isActive("yellow"));
}

TEST(Tracking, RoverForwardCamera) {
  CameraView view;
  view.intrinsics = Intrinsics::fromFov(640, 480, 1.05, 0.82);
  // Level camera 0.05 m above the persons' mid-height, at the rover's front, rover yaw 0.4.
  const double yaw = 0.4;
  const Eigen::Vector3d cam =
      Eigen::Vector3d(1.0, 0.5, 0) +
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0.12, 0.0, kTop / 2);
  view.map_T_optical = testing::forwardCamera(cam, yaw);
  DpPipeline pipe(tunedConfig(), std::make_unique<RoverGeometry>(kTop, 0.15));
  cv::RNG rng(4);
  for (int frame = 0; frame < 60; ++frame) {
    const double t = frame * 0.05;
    // Crossing in front of the rover at about 2 m.
    const Eigen::Vector2d rel(2.0, 0.6 - 0.4 * t);
    const Eigen::Vector2d truth = Eigen::Vector2d(cam.x(), cam.y()) + Eigen::Rotation2Dd(yaw) * rel;
    cv::Mat img;
    renderFloor(img, view.intrinsics, rng, 8.0);
    drawBox(img, view, truth, yaw + 0.2, 0.3, 0.2, kTop, kBlue);
    const FrameResult r = pipe.process(img, t, view);
    const TrackReport* b = find(r, "blue");
    ASSERT_NE(b, nullptr) << frame;
    EXPECT_TRUE(b->visible) << frame;
    if (frame >= 10) {
      EXPECT_LT((b->state.head<2>() - truth).norm(), 0.05 * rel.norm()) << frame;
    }
  }
}

}  // namespace
}  // namespace sar::vision
