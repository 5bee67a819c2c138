#include "adapter/dp_tracker.h"

#include <cv_bridge/cv_bridge.h>
#include <sar_msgs/DistressedPersonArray.h>

#include <utility>

#include "adapter/ros_conversions.h"
#include "sar_common/tf_wait.h"

namespace sar::vision_ros {

namespace {

std::unique_ptr<vision::TargetGeometry> makeGeometry(const DpTrackerParams& p) {
  if (p.mode == "uav") return std::make_unique<vision::UavGeometry>(p.target_height_m);
  return std::make_unique<vision::RoverGeometry>(p.target_height_m, p.target_half_depth_m);
}

}  // namespace

DpTracker::DpTracker(ros::NodeHandle& nh, DpTrackerParams params)
    : params_(std::move(params)),
      pipeline_(params_.pipeline, makeGeometry(params_)),
      tf_listener_(tf_buffer_) {
  pipeline_.setTrackOnly(params_.track_only);
  state_pub_ = nh.advertise<sar_msgs::DistressedPersonArray>("dp_state", 10);
  detections_pub_ = nh.advertise<sar_msgs::DistressedPersonArray>("dp_detections", 10);
  debug_pub_ = nh.advertise<sensor_msgs::Image>("debug_image", 1);
  image_sub_ = nh.subscribe("camera/image_raw", 2, &DpTracker::onImage, this);
  info_sub_ = nh.subscribe("camera/camera_info", 1, &DpTracker::onCameraInfo, this);
  rescued_sub_ = nh.subscribe("/mission/rescued", 10, &DpTracker::onRescued, this);
  track_only_sub_ = nh.subscribe("track_only", 10, &DpTracker::onTrackOnly, this);
  ROS_INFO("dp_tracker: %s mode for %s, pose %s -> %s, camera %s", params_.mode.c_str(),
           params_.agent.c_str(), params_.map_frame.c_str(), params_.base_frame.c_str(),
           params_.camera_frame.c_str());
}

void DpTracker::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg) {
  intrinsics_ = toIntrinsics(*msg);
}

void DpTracker::onRescued(const std_msgs::String& msg) {
  if (pipeline_.markRescued(msg.data)) {
    ROS_INFO("dp_tracker: %s is rescued and no longer tracked", msg.data.c_str());
  } else {
    ROS_WARN("dp_tracker: /mission/rescued names an unknown colour '%s'", msg.data.c_str());
  }
}

void DpTracker::onTrackOnly(const std_msgs::String& msg) {
  if (pipeline_.setTrackOnly(msg.data)) {
    ROS_INFO("dp_tracker: tracking %s", msg.data.empty() ? "every colour" : msg.data.c_str());
  } else {
    ROS_WARN("dp_tracker: track_only names an unknown colour '%s'", msg.data.c_str());
  }
}

std::optional<vision::CameraView> DpTracker::cameraView(const sensor_msgs::Image& image) {
  vision::CameraView view;
  if (intrinsics_ && intrinsics_->valid() && intrinsics_->width == static_cast<int>(image.width) &&
      intrinsics_->height == static_cast<int>(image.height)) {
    view.intrinsics = *intrinsics_;
  } else {
    if (!warned_fov_) {
      ROS_WARN("dp_tracker: no usable camera_info for %ux%u images; using the fields of view",
               image.width, image.height);
      warned_fov_ = true;
    }
    view.intrinsics =
        vision::Intrinsics::fromFov(static_cast<int>(image.width), static_cast<int>(image.height),
                                    params_.fov_h_rad, params_.fov_v_rad);
  }
  Eigen::Isometry3d map_T_base;
  try {
    map_T_base = toIsometry(common::lookupTransformWaiting(tf_buffer_, params_.map_frame,
                                                           params_.base_frame, image.header.stamp,
                                                           ros::Duration(params_.tf_timeout_s))
                                .transform);
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(2.0, "dp_tracker: no pose of %s at the image's time: %s",
                      params_.base_frame.c_str(), e.what());
    return std::nullopt;
  }
  if (!base_T_camera_tf_) {
    try {
      base_T_camera_tf_ = toIsometry(
          tf_buffer_.lookupTransform(params_.base_frame, params_.camera_frame, ros::Time(0))
              .transform);
      ROS_INFO("dp_tracker: camera mount from TF %s -> %s", params_.base_frame.c_str(),
               params_.camera_frame.c_str());
    } catch (const tf2::TransformException&) {
      if (!warned_mount_) {
        ROS_INFO("dp_tracker: no TF %s -> %s yet; using ~camera_mount", params_.base_frame.c_str(),
                 params_.camera_frame.c_str());
        warned_mount_ = true;
      }
    }
  }
  // camera_mount is a REP-103 frame; the TF frame is optical unless configured otherwise.
  Eigen::Isometry3d camera_T_optical = Eigen::Isometry3d::Identity();
  if (!base_T_camera_tf_ || !params_.camera_frame_is_optical)
    camera_T_optical.linear() = vision::bodyFromOptical();
  const Eigen::Isometry3d& base_T_camera =
      base_T_camera_tf_ ? *base_T_camera_tf_ : params_.base_T_camera_default;
  view.map_T_optical = map_T_base * base_T_camera * camera_T_optical;
  return view;
}

void DpTracker::onImage(const sensor_msgs::ImageConstPtr& msg) {
  const auto view = cameraView(*msg);
  if (!view) return;
  cv_bridge::CvImageConstPtr cv;
  try {
    cv = cv_bridge::toCvShare(msg, "bgr8");
  } catch (const cv_bridge::Exception& e) {
    ROS_WARN_THROTTLE(5.0, "dp_tracker: cannot use a %s image: %s", msg->encoding.c_str(),
                      e.what());
    return;
  }
  const vision::FrameResult result = pipeline_.process(cv->image, msg->header.stamp.toSec(), *view);

  std_msgs::Header header;
  header.stamp = msg->header.stamp;
  header.frame_id = params_.map_frame;
  sar_msgs::DistressedPersonArray state, detections;
  state.header = detections.header = header;
  for (const auto& t : result.tracks) {
    state.persons.push_back(toPersonMsg(t, header, params_.agent));
    if (t.fresh_detection)
      detections.persons.push_back(
          toDetectionMsg(t, header, params_.agent, params_.pipeline.ekf.r_diag));
  }
  state_pub_.publish(state);
  if (!detections.persons.empty()) detections_pub_.publish(detections);

  if (params_.publish_debug_image && debug_pub_.getNumSubscribers() > 0) {
    cv::Mat canvas = cv->image.clone();
    vision::drawOverlay(canvas, result, *view, pipeline_.geometry());
    debug_pub_.publish(cv_bridge::CvImage(msg->header, "bgr8", canvas).toImageMsg());
  }
}

}  // namespace sar::vision_ros
