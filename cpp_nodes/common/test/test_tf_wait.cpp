// lookupTransformWaiting on a simulated clock (ros::Time::setNow), without a ROS master: it waits
// while the clock runs, gives up at the timeout of ROS time, and gives up after the stall of wall
// time when the clock stands still.
#include <gtest/gtest.h>
#include <tf2/exceptions.h>

#include <atomic>
#include <thread>

#include "sar_common/tf_wait.h"

namespace sar::common {
namespace {

geometry_msgs::TransformStamped transformAt(double t, double x) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = ros::Time(t);
  m.header.frame_id = "map";
  m.child_frame_id = "laser";
  m.transform.translation.x = x;
  m.transform.rotation.w = 1.0;
  return m;
}

class TfWait : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ros::Time::init(); }  // then setNow: simulated time
};

// Advances the simulated clock by 1 ms every 1 ms of wall time while it lives; from `at` on, the
// buffer receives the transform at every tick.
class RunningClock {
 public:
  RunningClock(tf2::BufferCore* buffer, double start, double at) {
    ros::Time::setNow(ros::Time(start));
    thread_ = std::thread([this, buffer, start, at] {
      for (int i = 1; !stop_; ++i) {
        const double t = start + i * 1e-3;
        ros::Time::setNow(ros::Time(t));
        if (t >= at) buffer->setTransform(transformAt(t, 2.0), "test");
        ros::WallDuration(1e-3).sleep();
      }
    });
  }
  ~RunningClock() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST_F(TfWait, AnAvailableTransformComesAtOnceEvenWithoutATimeout) {
  tf2::BufferCore buffer;
  ros::Time::setNow(ros::Time(10.0));
  buffer.setTransform(transformAt(9.9, 1.0), "test");
  buffer.setTransform(transformAt(10.1, 3.0), "test");
  const auto t = lookupTransformWaiting(buffer, "map", "laser", ros::Time(10.0), ros::Duration(0));
  EXPECT_NEAR(t.transform.translation.x, 2.0, 1e-9);  // interpolated
  EXPECT_NEAR(lookupTransformWaiting(buffer, "map", "laser", ros::Time(0), ros::Duration(0))
                  .transform.translation.x,
              3.0, 1e-9);  // the latest
  EXPECT_THROW(lookupTransformWaiting(buffer, "map", "laser", ros::Time(10.2), ros::Duration(0)),
               tf2::ExtrapolationException);
}

TEST_F(TfWait, WaitsWhileTheClockRunsForATransformThatComes) {
  tf2::BufferCore buffer;
  buffer.setTransform(transformAt(20.0, 1.0), "test");
  RunningClock clock(&buffer, 20.0, 20.05);
  const auto t =
      lookupTransformWaiting(buffer, "map", "laser", ros::Time(20.04), ros::Duration(1.0));
  EXPECT_GT(t.transform.translation.x, 1.0);
  EXPECT_LT(ros::Time::now().toSec(), 20.5);
}

TEST_F(TfWait, GivesUpAtTheTimeoutOfRosTimeWhileTheClockRuns) {
  tf2::BufferCore buffer;
  buffer.setTransform(transformAt(30.0, 1.0), "test");
  RunningClock clock(&buffer, 30.0, 1e9);  // never
  const ros::WallTime w0 = ros::WallTime::now();
  EXPECT_THROW(lookupTransformWaiting(buffer, "map", "laser", ros::Time(30.5), ros::Duration(0.1)),
               tf2::ExtrapolationException);
  EXPECT_GE(ros::Time::now().toSec(), 30.1);
  EXPECT_LT((ros::WallTime::now() - w0).toSec(), kClockStall.toSec());  // not the stall
}

TEST_F(TfWait, GivesUpAfterTheStallWhenTheClockStandsStill) {
  tf2::BufferCore buffer;
  ros::Time::setNow(ros::Time(40.0));
  buffer.setTransform(transformAt(39.9, 1.0), "test");
  const ros::WallTime w0 = ros::WallTime::now();
  EXPECT_THROW(lookupTransformWaiting(buffer, "map", "laser", ros::Time(40.0), ros::Duration(0.2),
                                      ros::WallDuration(0.3)),
               tf2::ExtrapolationException);
  const double waited = (ros::WallTime::now() - w0).toSec();
  EXPECT_GE(waited, 0.3);
  EXPECT_LT(waited, 2.0);
  EXPECT_THROW(lookupTransformWaiting(buffer, "map", "nowhere", ros::Time(0), ros::Duration(5.0),
                                      ros::WallDuration(0.05)),
               tf2::LookupException);
}

}  // namespace
}  // namespace sar::common
