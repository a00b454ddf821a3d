#pragma once
// One opponent camera's racket pixels for one 60 Hz frame: the per-camera CRF tracker's window
// and the pixels in it whose colour score passes the threshold (the anticipation paper, §III-A).
// The input of RacketStereo and RacketPoseEstimator; the mask is borrowed, not owned.

#include <opencv2/core.hpp>

namespace ttbot::perception {

struct RacketView {
  int camera = 0;                 // index into the estimator's cameras
  bool valid = false;             // frame present and the tracker confident
  cv::Rect window;                // tracker window in the (distorted) image [pixel]
  const cv::Mat* mask = nullptr;  // CV_8U, window.size(); nonzero = racket pixel
};

}  // namespace ttbot::perception
