#pragma once
// Rim points of the opponent's racket from one camera pair (the anticipation paper, §III-A:
// "match the leftmost and the rightmost racket points along epipolar lines; triangulate").
//
// The planes through both optical centres (the epipolar pencil, Hartley & Zisserman §9.1) cut
// each image in a pair of conjugate epipolar lines. For cameras a, b with centres C_a, C_b and
// the baseline direction b̂, a plane of the pencil has the normal m(θ) = cos θ e₁ + sin θ e₂
// (e₁, e₂ ⟂ b̂); in camera c its line in undistorted normalised coordinates is
//   (R_c m)ᵀ [x; y; 1] = 0.
// The sweep takes `lines_per_pair` planes evenly over the angular range that the racket pixels
// of both views span (each row's outermost racket pixels bound it), minus an inset at both
// tangents where the line grazes the outline and the extremes are ill-defined. Along each line
// it walks in steps of ~sample_step_px through the *distorted* image (each sample distorted by
// the lens model, so the curved image of the line is followed exactly), samples the mask
// bilinearly and takes the first rising and the last falling crossing of 0.5, interpolated
// linearly between samples (sub-pixel). Runs shorter than min_run_px (isolated false pixels) are
// skipped; a run cut by the window is no rim crossing. Both lines are walked in the direction
// d = (m_y, −m_x) of the line's camera-frame normal, which turns the ray positively about m in
// either camera, so first↔first and last↔last are the same rim points of the blade (the chord's
// ends keep their order in both views unless the chord points between the two centres).
// Sub-pixel refinement: a binary mask puts each crossing at the midpoint between an inside and
// an outside pixel centre, up to ±0.5 pixel off the true outline, and on a blade of ~11 pixels
// radius that is centimetres of depth. So each view's outline is also fitted with a conic in
// undistorted normalised coordinates (the image of a circle under a pinhole is exactly a conic):
// each row's and column's outermost runs of ≥ 2 pixels give the outline points (isolated false
// pixels do not), algebraic least squares with a + c = 1 (Bookstein 1979; invariant under
// Euclidean motions, excludes only a + c = 0), points beyond conic_outlier_px by the Sampson
// distance dropped and the fit repeated; it must be an ellipse. A walked crossing within
// conic_snap_px of the line's intersection with that ellipse moves onto it; one farther away
// (the rim hidden, or cut by the window) keeps its walked position.
// Each matched pair lies in one epipolar plane, so the two rays meet; the point is the mid-point
// of their closest approach.
//
// Allocation-free; the cameras are copied (at most kMaxCameras).

#include <Eigen/Core>
#include <array>

#include "common/serialize.h"
#include "perception/camera_model.h"
#include "perception/racket_view.h"

namespace ttbot::perception {

struct RacketStereoConfig {
  int lines_per_pair = 32;      ///< epipolar lines swept per camera pair
  double line_inset = 0.1;      ///< fraction of the angular range left out at each tangent
  double sample_step_px = 0.5;  ///< walking step along a line [pixel]
  double min_run_px = 2.0;      ///< shortest run of racket pixels that counts [pixel]
  double conic_snap_px = 1.5;   ///< a crossing this close to the fitted outline moves onto it [pixel]
  double conic_outlier_px = 1.5;  ///< outline points farther from the first conic are dropped [pixel]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("lines_per_pair", &lines_per_pair, "epipolar lines swept per camera pair", Limits::Range(1, 128));
    a->Visit("line_inset", &line_inset, "fraction of the swept angular range left out at each tangent", Limits::Range(0, 0.45));
    a->Visit("sample_step_px", &sample_step_px, "walking step along an epipolar line [pixel]", Limits::Range(0.05, 5));
    a->Visit("min_run_px", &min_run_px, "shortest run of racket pixels along a line that counts [pixel]", Limits::Range(0, 50));
    a->Visit("conic_snap_px", &conic_snap_px, "a crossing this close to the fitted outline ellipse moves onto it (0: never) [pixel]", Limits::Range(0, 20));
    a->Visit("conic_outlier_px", &conic_outlier_px, "outline points farther from the first conic fit are dropped [pixel]", Limits::Range(0.1, 50));
  }
  /// Throws std::invalid_argument naming the field out of range.
  void Check() const;
};

/// One view's mask before pairing: its size, centroid and the outermost racket pixel of each row
/// (undistorted, normalised), which bound the racket's angular extent seen from this camera.
struct MaskSummary {
  static constexpr int kMaxRows = 1080;  // taller windows are summarised on every k-th row
  static constexpr int kMaxOutline = 4 * kMaxRows;
  int pixels = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< distorted image [pixel]
  int n_extremes = 0;
  std::array<Eigen::Vector2d, 2 * kMaxRows> extremes;  ///< normalised, undistorted
  Eigen::Vector2d box_lo = Eigen::Vector2d::Zero();    ///< the window's normalised bounding box
  Eigen::Vector2d box_hi = Eigen::Vector2d::Zero();
  int n_outline = 0;
  std::array<Eigen::Vector2d, kMaxOutline> outline;  ///< outline points, normalised, undistorted
  /// Outline ellipse a X² + b XY + c Y² + d X + e Y + f = 0 in X = (x − conic_mean) / conic_scale.
  bool has_conic = false;
  Eigen::Matrix<double, 6, 1> conic = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector2d conic_mean = Eigen::Vector2d::Zero();
  double conic_scale = 1.0;
};

class RacketStereo {
 public:
  static constexpr int kMaxCameras = 8;

  RacketStereo(const CameraModel* cameras, int n_cameras, const RacketStereoConfig& config = {});

  /// Throws std::invalid_argument for a view that breaks RacketView's contract (camera index,
  /// mask missing / not CV_8U / not window.size(), window outside the image).
  void Summarize(const RacketView& view, MaskSummary* out) const;

  /// Rim points of views a and b (different cameras, summarised): at most `capacity` points
  /// written in `points`, two per epipolar line; returns their number.
  int Match(const RacketView& a, const MaskSummary& sa, const RacketView& b, const MaskSummary& sb,
            Eigen::Vector3d* points, int capacity) const;

  const CameraModel& camera(int i) const { return cameras_[i]; }
  int n_cameras() const { return n_; }
  const RacketStereoConfig& config() const { return config_; }

 private:
  // First and last rim crossing along the line with camera-frame normal `m_cam`, as normalised
  // coordinates; each flag says whether that end was found.
  void Extremes(const CameraModel& cam, const RacketView& view, const MaskSummary& s, const Eigen::Vector3d& m_cam,
                bool* first_ok, Eigen::Vector2d* first, bool* last_ok, Eigen::Vector2d* last) const;

  // The outline conic of s from its outline points (sets s->has_conic).
  void FitOutline(const CameraModel& cam, MaskSummary* s) const;

  std::array<CameraModel, kMaxCameras> cameras_;
  int n_ = 0;
  RacketStereoConfig config_;
};

/// Bilinear value of a binary mask (nonzero = 1) at a distorted image point; 0 outside the window.
double SampleMask(const RacketView& view, const Eigen::Vector2d& pixel);

/// Mid-point of the closest approach of rays C_a + λ d_a and C_b + μ d_b; false when they are
/// (nearly) parallel or meet behind either centre.
bool MidpointOfRays(const Eigen::Vector3d& ca, const Eigen::Vector3d& da, const Eigen::Vector3d& cb,
                    const Eigen::Vector3d& db, Eigen::Vector3d* point);

}  // namespace ttbot::perception
