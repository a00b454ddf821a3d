#pragma once
// One 200 Hz ball frame set: candidates of every camera → one 3-D point → the ball filter
// (the perception issue, items 3–4, joined).
//
// Association: while the filter tracks, each camera's candidate nearest to the filter's predicted
// position projected into that camera is taken if it lies within association_px; otherwise (no
// track, or nothing near) the best-scored candidate. If those views do not triangulate to a
// consistent point, the combinations of the best max_candidates per camera are tried and the
// one with the most consistent views (then the smallest reprojection RMS) is kept.
// Triangulation gates single wrong views (perception/triangulation.h); the filter gates points
// (perception/ball_filter.h).
//
// Flights: the filter restarts on a new flight (a hit, a serve) and after a lost track. A new
// perceived flight — what the planner keys its decisions on — is counted when the filter's first
// estimate of a new track moves the other way along x than the last flight did, starts more than
// new_flight_jump_m away from where the last track was heading (a new serve while an old ball is
// still seen), or when no point was accepted for new_flight_gap_s before it; a restart of the same ball the same way (a poor
// initial fit recovering, a short occlusion) keeps the flight, so the planner keeps its decision.
//
// Reported points: a tracked ball's points are reported at once (point_ok: accepted, or gated by
// the filter but within gated_report_m of its prediction); the points that start a track wait until it is one (fast enough for a ball) and
// are released then (released/released_n): those from the filter's first fitted point on (a new
// flight's far points that were reported at once are not repeated); those of dropped (slow)
// tracks, those before the fitted ones, and those the filter ignored (a frame time seen before)
// are never reported. A released point can be older than one reported at once by the old track,
// by less than the filter's lost_timeout (a new flight's far points follow the last accepted one
// within it).
//
// Clutter: a new track slower than min_flight_speed (a ball-coloured object that moves, such as a
// logo on the opponent's shirt, triangulates to a real 3-D point) is dropped, and points within
// clutter_radius_m of where it went are taken for it — not published, not filtered — until it has
// not been seen for clutter_memory_s; a tracked ball is never suppressed.
//
// Allocation-free after construction.

#include <array>

#include "common/serialize.h"
#include "perception/ball_detection.h"
#include "perception/ball_filter.h"
#include "perception/triangulation.h"

namespace ttbot::perception {

struct BallPipelineConfig {
  TriangulationConfig triangulation;
  BallFilterConfig filter;
  double association_px = 20.0;  ///< a candidate this close to the predicted pixel is the ball [pixel]
  int max_candidates = 3;        ///< per camera, for the combination search
  double min_score = 0.1;        ///< candidates below this score are ignored [1]
  double new_flight_gap_s = 0.3; ///< a track restarted after this long without points is a new flight [s]
  double gated_report_m = 0.1;        ///< a gated point this close to the prediction is still reported [m]
  double min_flight_speed = 1.5;      ///< slower tracks are clutter, not a ball in play [m/s]
  double hover_speed = 0.5;           ///< a tracked object slower than this ...
  double slow_track_s = 0.05;         ///< ... for this long is clutter (a real ball falls) [s]
  double clutter_radius_m = 0.12;     ///< points this close to known clutter are clutter [m]
  double clutter_memory_s = 3.0;      ///< clutter is forgotten after this long unseen [s]
  double new_flight_jump_m = 0.25;  ///< a track restarted this far from the old one's course is a new flight [m]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("triangulation", &triangulation, "3-D point from the cameras' candidates");
    a->Visit("filter", &filter, "ball state estimator");
    a->Visit("association_px", &association_px, "gate around the predicted pixel [pixel]", Limits::Range(1, 500));
    a->Visit("max_candidates", &max_candidates, "candidates per camera in the combination search", Limits::Range(1, 4));
    a->Visit("min_score", &min_score, "lowest candidate score used [1]", Limits::Range(0, 1));
    a->Visit("new_flight_gap_s", &new_flight_gap_s, "gap without points after which a track is a new flight [s]",
             Limits::Range(0.01, 10));
    a->Visit("gated_report_m", &gated_report_m, "gated points this close to the prediction are reported [m]",
             Limits::Range(0, 10));
    a->Visit("min_flight_speed", &min_flight_speed, "new tracks slower than this are clutter [m/s]", Limits::Range(0, 50));
    a->Visit("hover_speed", &hover_speed, "a tracked object slower than this for slow_track_s is clutter [m/s]",
             Limits::Range(0, 50));
    a->Visit("slow_track_s", &slow_track_s, "a track slower than hover_speed for this long is clutter [s]",
             Limits::Range(0, 10));
    a->Visit("clutter_radius_m", &clutter_radius_m, "points this close to known clutter are clutter [m]", Limits::Range(0, 2));
    a->Visit("clutter_memory_s", &clutter_memory_s, "clutter forgotten after this long unseen [s]", Limits::Range(0, 60));
    a->Visit("new_flight_jump_m", &new_flight_jump_m, "distance from the old track's course that makes a new flight [m]",
             Limits::Range(0.01, 10));
  }
};

/// Candidates of one camera's frame: n < 0 when the frame is missing (dropped, dead camera).
struct CameraCandidates {
  const BallDetection* detections = nullptr;
  int n = -1;
};

struct FrameSetResult {
  double t = 0;
  bool have_point = false;
  TriangulationResult point;
  int camera_mask = 0;           ///< bit c: camera c's candidate is part of the point
  int frames = 0;                ///< cameras that delivered a frame
  BallFilter::Outcome outcome = BallFilter::Outcome::kIgnored;
  bool have_state = false;       ///< the filter tracks (state valid)
  BallEstimate state;
  int flight_id = 0;             ///< perceived flight (0: none yet)
  bool new_flight = false;       ///< this frame set started flight_id
  bool point_ok = false;         ///< this frame set's point is the ball's (accepted by the track)
  struct Released {
    double t;
    Eigen::Vector3d point;
    int camera_mask;
    double rms_px;
  };
  /// Points of earlier frame sets that became the ball's now (a new track's initial points,
  /// this frame set's included), oldest first; valid until the next Process.
  const Released* released = nullptr;
  int released_n = 0;
};

class BallPipeline {
 public:
  static constexpr int kMaxCameras = Triangulator::kMaxCameras;

  /// Throws std::invalid_argument on a bad config or more than kMaxCameras cameras.
  BallPipeline(const CameraModel* cameras, int n_cameras, const BallPipelineConfig& config);

  /// Processes the frame set of time t; candidates[c] for camera c (n_cameras entries).
  const FrameSetResult& Process(double t, const CameraCandidates* candidates);

  /// The filter's prediction for time t projected into camera c (for the detectors' ROI hints).
  bool PredictPixel(int camera, double t, Eigen::Vector2d* pixel) const;
  /// PredictPixel for cameras 0..n-1 at one time: the filter is predicted once, not once per
  /// camera (the same pixels; the robot's hints for every camera's next exposure).
  void PredictPixels(double t, int n, Eigen::Vector2d* pixels, bool* ok) const;

  const BallFilter& filter() const { return filter_; }
  const FrameSetResult& last() const { return result_; }
  int n_cameras() const { return triangulator_.n_cameras(); }
  int64_t clutter_points() const { return clutter_points_; }  ///< points dropped as clutter
  int64_t slow_tracks() const { return slow_tracks_; }        ///< tracks dropped as too slow

 private:
  // The filter's position at t (tracking, t not before the filter's time), for the pixel hints.
  bool PredictedPosition(double t, Eigen::Vector3d* pos) const;
  bool Choose(double t, const CameraCandidates* candidates);
  bool SearchCombinations(const CameraCandidates* candidates);
  void UpdateFlight(double t);
  void ReleasePoints(double t, bool was_tracking);
  bool TrackStarted() const;  // this frame set's point started the filter's track
  bool IsKnownClutter(double t);  // this frame set's point is known clutter (and follows it)
  void DropSlowTrack(double t);   // a slow or hovering track is clutter

  BallPipelineConfig config_;
  Triangulator triangulator_;
  BallFilter filter_;
  FrameSetResult result_;
  std::array<Observation, kMaxCameras> obs_{};
  std::array<int, kMaxCameras> obs_camera_{};
  int flight_id_ = 0;
  int last_direction_ = 0;  // sign of v_x of the current flight (0: none)
  std::array<FrameSetResult::Released, BallFilterConfig::kMaxPoints> pending_{};  // points not yet the ball's
  int pending_n_ = 0;
  bool have_prediction_ = false;  // of this frame set, by Choose
  Eigen::Vector3d prediction_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d clutter_p_ = Eigen::Vector3d::Zero();
  double clutter_t_ = -1e9;
  double slow_since_ = 0;  // start of the current track's slow stretch
  int64_t clutter_points_ = 0, slow_tracks_ = 0;
  double last_track_t_ = -1e9;  // last accepted point: time, filtered position and velocity
  Eigen::Vector3d last_track_p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_track_v_ = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::perception
