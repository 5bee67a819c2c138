#include "sar_vision/dp_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace sar::vision {

TargetTrack::TargetTrack(const ColorSpec& color, const PipelineConfig& config)
    : color_(color), config_(config), camshift_(color, config.camshift), ekf_(config.ekf) {
  report_.color = color.name;
}

void TargetTrack::reset() {
  has_filter_ = false;
  area_ref_m2_ = 0.0;
  report_ = TrackReport();
  report_.color = color_.name;
}

bool TargetTrack::measure(const CamShiftResult& r, double t_s, const CameraView& view,
                          const TargetGeometry& geometry) {
  const PixelMeasurement m{r.window.center.x, r.window.center.y, r.window.extent_h_px};
  const auto z = geometry.locate(m, view);
  if (!z) return false;
  const auto p = geometry.project(*z, view);
  if (!p || !(p->px_per_m > 0)) return false;
  const double area_m2 = r.window.mass_px / (p->px_per_m * p->px_per_m);
  // The reference follows growth quickly and shrinkage slowly, so that a target disappearing
  // behind something does not drag it down.
  constexpr double kGrowGain = 0.2, kShrinkGain = 0.05;
  if (area_ref_m2_ > 0 && area_m2 < config_.occlusion_min_area_ratio * area_ref_m2_) {
    // Rejected, but the reference still creeps down towards it: a smaller area that persists is a
    // change the geometry does not model (after the UAV's supply signal at 1 m, where the person's
    // sides are in view too, the reference had grown), and without this the track stayed occluded
    // until it was lost, the person in full view. At 55 % of the reference it is accepted again
    // after ~4 images, at 30 % (a real occlusion) after ~25.
    area_ref_m2_ += kShrinkGain * (area_m2 - area_ref_m2_);
    return false;
  }
  if (area_ref_m2_ <= 0) {
    area_ref_m2_ = area_m2;
  } else {
    const double gain = area_m2 > area_ref_m2_ ? kGrowGain : kShrinkGain;
    area_ref_m2_ += gain * (area_m2 - area_ref_m2_);
  }
  if (!has_filter_) {
    ekf_.init(*z);
    filter_time_s_ = t_s;
    has_filter_ = true;
  } else {
    ekf_.update(*z);
  }
  last_px_per_m_ = p->px_per_m;
  camshift_.adaptModel();
  last_seen_s_ = t_s;
  report_.has_estimate = true;
  report_.lost = false;
  report_.visible = true;
  report_.occluded = false;
  report_.measurement = *z;
  report_.window = r.window;
  report_.bhattacharyya_distance = r.bhattacharyya_distance;
  return true;
}

void TargetTrack::trackFrame(const cv::Mat& bgr, double t_s, const CameraView& view,
                             const TargetGeometry& geometry) {
  report_.visible = false;
  report_.occluded = false;
  report_.fresh_detection = false;
  if (!has_filter_) return;
  ekf_.predict(t_s - filter_time_s_);
  filter_time_s_ = t_s;
  const auto pred = geometry.project(ekf_.state().head<2>(), view);
  if (!pred || pred->u < 0 || pred->v < 0 || pred->u >= bgr.cols || pred->v >= bgr.rows) {
    return;  // out of view: the filter coasts, the detector looks for the colour
  }
  // Start CamShift at the predicted position (TR Figure 4), with the last window's size scaled
  // by the change of image scale.
  const double scale =
      last_px_per_m_ > 0 ? std::clamp(pred->px_per_m / last_px_per_m_, 0.25, 4.0) : 1.0;
  const cv::Rect& last = report_.window.window;
  const int w =
      std::clamp(static_cast<int>(std::lround(std::max(last.width, 4) * scale)), 4, bgr.cols);
  const int h =
      std::clamp(static_cast<int>(std::lround(std::max(last.height, 4) * scale)), 4, bgr.rows);
  const cv::Rect start(static_cast<int>(std::lround(pred->u - 0.5 * (w - 1))),
                       static_cast<int>(std::lround(pred->v - 0.5 * (h - 1))), w, h);
  const CamShiftResult r = camshift_.track(bgr, start);
  if (r.found && !r.occluded && measure(r, t_s, view, geometry)) return;
  report_.occluded = true;
  report_.bhattacharyya_distance = r.found ? r.bhattacharyya_distance : 1.0;
}

void TargetTrack::acquire(const cv::Mat& bgr, double t_s, const CameraView& view,
                          const TargetGeometry& geometry, const Detection& detection) {
  // A new track learns a new model; a coasting one keeps its original model (TR §3.3).
  if (!has_filter_) {
    if (!camshift_.learn(bgr, detection.box)) return;
    area_ref_m2_ = 0.0;
  }
  const CamShiftResult r = camshift_.track(bgr, detection.box);
  if (!r.found || r.occluded) return;
  if (measure(r, t_s, view, geometry)) report_.fresh_detection = true;
}

const TrackReport& TargetTrack::finishFrame(double t_s) {
  if (!report_.has_estimate) return report_;
  report_.seconds_since_seen = std::max(0.0, t_s - last_seen_s_);
  if (has_filter_ && report_.seconds_since_seen > config_.lost_timeout_s) {
    has_filter_ = false;  // the colour goes back to detection; the last estimate is kept
    report_.lost = true;
    report_.occluded = false;
  }
  if (has_filter_) {
    report_.state = ekf_.state();
    report_.covariance = ekf_.covariance();
  }
  return report_;
}

DpPipeline::DpPipeline(PipelineConfig config, std::unique_ptr<TargetGeometry> geometry)
    : config_(std::move(config)),
      geometry_(std::move(geometry)),
      detector_(config_.colors, config_.detector) {
  for (const auto& c : config_.colors) tracks_.push_back(std::make_unique<TargetTrack>(c, config_));
}

bool DpPipeline::isActive(const std::string& color) const {
  const bool known = std::any_of(config_.colors.begin(), config_.colors.end(),
                                 [&](const ColorSpec& c) { return c.name == color; });
  return known && rescued_.count(color) == 0 && (track_only_.empty() || track_only_ == color);
}

bool DpPipeline::markRescued(const std::string& color) {
  for (size_t i = 0; i < config_.colors.size(); ++i) {
    if (config_.colors[i].name != color) continue;
    rescued_.insert(color);
    tracks_[i]->reset();
    return true;
  }
  return false;
}

bool DpPipeline::setTrackOnly(const std::string& color) {
  if (!color.empty() && std::none_of(config_.colors.begin(), config_.colors.end(),
                                     [&](const ColorSpec& c) { return c.name == color; }))
    return false;
  track_only_ = color;
  for (size_t i = 0; i < config_.colors.size(); ++i)
    if (!isActive(config_.colors[i].name)) tracks_[i]->reset();
  return true;
}

FrameResult DpPipeline::process(const cv::Mat& bgr, double t_s, const CameraView& view) {
  FrameResult result;
  if (t_s < last_time_s_) {  // time jumped back (a restarted simulation or a replayed bag)
    for (auto& t : tracks_) t->reset();
  }
  last_time_s_ = t_s;
  const size_t n = config_.colors.size();
  std::vector<bool> active(n), wanted(n, false);
  bool any_wanted = false;
  for (size_t i = 0; i < n; ++i) {
    active[i] = isActive(config_.colors[i].name);
    if (!active[i]) continue;
    tracks_[i]->trackFrame(bgr, t_s, view, *geometry_);
    wanted[i] = tracks_[i]->wantsDetection();
    any_wanted = any_wanted || wanted[i];
  }
  if (any_wanted) {
    result.detections = detector_.detect(bgr, wanted);
    result.ran_detection = true;
    for (size_t i = 0; i < n; ++i) {
      if (!wanted[i]) continue;
      const auto it =
          std::find_if(result.detections.begin(), result.detections.end(),
                       [&](const Detection& d) { return d.color == config_.colors[i].name; });
      if (it != result.detections.end()) tracks_[i]->acquire(bgr, t_s, view, *geometry_, *it);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const TrackReport& r = tracks_[i]->finishFrame(t_s);
    if (r.has_estimate) result.tracks.push_back(r);
  }
  return result;
}

namespace {

cv::Scalar drawColor(const std::string& name) {
  if (name == "blue") return {255, 64, 0};
  if (name == "yellow") return {0, 220, 255};
  return {255, 255, 255};
}

}  // namespace

void drawOverlay(cv::Mat& bgr, const FrameResult& result, const CameraView& view,
                 const TargetGeometry& geometry) {
  for (const auto& d : result.detections) cv::rectangle(bgr, d.box, drawColor(d.color), 1);
  int line = 0;
  for (const auto& t : result.tracks) {
    const cv::Scalar c = drawColor(t.color);
    if (t.visible) {
      const TrackWindow& w = t.window;
      cv::ellipse(
          bgr,
          cv::RotatedRect(
              w.center, cv::Size2f(static_cast<float>(w.length_px), static_cast<float>(w.width_px)),
              static_cast<float>(w.angle_rad * 180.0 / M_PI)),
          cv::Scalar(0, 255, 0), 1);
      cv::rectangle(bgr, w.window, c, 1);
    }
    if (!t.lost) {
      if (const auto p = geometry.project(t.state.head<2>(), view)) {
        const cv::Point pt(static_cast<int>(std::lround(p->u)),
                           static_cast<int>(std::lround(p->v)));
        cv::drawMarker(bgr, pt, t.occluded ? cv::Scalar(0, 128, 255) : c, cv::MARKER_CROSS, 12, 2);
      }
    }
    char text[128];
    std::snprintf(text, sizeof(text), "%s (%.2f, %.2f) %s %.1fs", t.color.c_str(), t.state(0),
                  t.state(1),
                  t.lost       ? "LOST"
                  : t.visible  ? "visible"
                  : t.occluded ? "occluded"
                               : "out of view",
                  t.seconds_since_seen);
    cv::putText(bgr, text, cv::Point(4, 14 + 14 * line++), cv::FONT_HERSHEY_PLAIN, 1.0, c, 1);
  }
}

}  // namespace sar::vision
