#pragma once
// What a simulated ball camera shows and how its sensor misbehaves (imaging/ball_camera_renderer.h).
// Colours are BGR in [0, 255] as OpenCV stores them.

#include <array>
#include <cstdint>
#include <stdexcept>

#include "common/serialize.h"

namespace ttbot::sim {

using Bgr = std::array<double, 3>;

struct BallImageConfig {
  // Scene colours.
  Bgr ball_bgr = {20, 105, 245};     ///< ITTF orange, lit side
  Bgr table_bgr = {95, 45, 18};      ///< dark blue top
  Bgr line_bgr = {235, 235, 235};    ///< white lines and the net's top band
  Bgr net_bgr = {45, 45, 45};        ///< mesh, blended 50 % with what lies behind it
  Bgr floor_bgr = {75, 90, 110};     ///< sports floor
  Bgr wall_bgr = {170, 172, 178};
  Bgr skin_bgr = {120, 150, 205};
  Bgr shirt_bgr = {140, 70, 35};
  Bgr trousers_bgr = {50, 45, 40};
  Bgr blade_red_bgr = {35, 30, 190};    ///< forehand rubber
  Bgr blade_black_bgr = {30, 30, 30};   ///< backhand rubber
  Bgr handle_bgr = {95, 140, 175};      ///< wood
  Bgr distractor_bgr = {25, 110, 240};  ///< ball-coloured spots, wristband and shirt logo

  // Ball shading: Lambertian light from straight above, brightness = ambient + diffuse max(0, n·z).
  double ambient = 0.65;
  double diffuse = 0.35;

  // Exposure and sampling.
  double exposure_s = 0.002;        ///< shutter open time, centred on the frame time
  bool motion_blur = true;          ///< average over sub-exposure positions (else one position)
  double blur_step_px = 0.5;        ///< image distance between sub-exposure positions
  int max_blur_samples = 24;
  int supersample = 4;              ///< n×n coverage samples per pixel for the ball

  double figure_redraw_px = 0.3;    ///< the figure is redrawn when a projected point of it moves this far

  // Sensor.
  double noise_sigma = 2.0;         ///< additive Gaussian read noise [DN]
  double gain_drift_per_sqrt_s = 0.02;  ///< random walk of the exposure gain [1/√s]
  double gain_limit = 0.08;         ///< |gain − 1| stays below this
  int gain_band_rows = 8;           ///< static rows re-exposed per frame (the gain reaches the whole image slowly)

  // Scene content.
  int scene_seed = 1;               ///< room layout; the same for every camera of a rig
  int clutter_rectangles = 40;      ///< posters, boxes and textures on the walls
  int static_distractors = 8;       ///< ball-coloured spots on walls and balls lying on the floor
  bool moving_distractors = true;   ///< orange wristband and shirt logo on the opponent
  bool draw_opponent = true;

  // Failures.
  double frame_drop_probability = 0.0;
  double dead_after_s = -1.0;       ///< < 0: never; the camera delivers nothing from this time on

  void Check() const {
    if (!(max_blur_samples >= 1 && max_blur_samples <= 64))
      throw std::invalid_argument("BallImageConfig.max_blur_samples must be in [1, 64]");
    if (!(supersample >= 1 && supersample <= 8))
      throw std::invalid_argument("BallImageConfig.supersample must be in [1, 8]");
    if (!(exposure_s >= 0)) throw std::invalid_argument("BallImageConfig.exposure_s must be >= 0");
    if (!(blur_step_px > 0)) throw std::invalid_argument("BallImageConfig.blur_step_px must be > 0");
    if (!(noise_sigma >= 0 && noise_sigma <= 40)) throw std::invalid_argument("BallImageConfig.noise_sigma must be in [0, 40]");
    if (!(gain_band_rows >= 1)) throw std::invalid_argument("BallImageConfig.gain_band_rows must be >= 1");
    if (!(frame_drop_probability >= 0 && frame_drop_probability <= 1))
      throw std::invalid_argument("BallImageConfig.frame_drop_probability must be in [0, 1]");
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    const Limits c = Limits::Range(0, 255);
    a->Visit("ball_bgr", &ball_bgr, "ball colour on its lit side, BGR [DN]", c);
    a->Visit("table_bgr", &table_bgr, "table top colour, BGR [DN]", c);
    a->Visit("line_bgr", &line_bgr, "table lines and net band colour, BGR [DN]", c);
    a->Visit("net_bgr", &net_bgr, "net mesh colour, BGR [DN]", c);
    a->Visit("floor_bgr", &floor_bgr, "floor colour, BGR [DN]", c);
    a->Visit("wall_bgr", &wall_bgr, "wall colour, BGR [DN]", c);
    a->Visit("skin_bgr", &skin_bgr, "opponent's skin colour, BGR [DN]", c);
    a->Visit("shirt_bgr", &shirt_bgr, "opponent's shirt colour, BGR [DN]", c);
    a->Visit("trousers_bgr", &trousers_bgr, "opponent's trousers colour, BGR [DN]", c);
    a->Visit("blade_red_bgr", &blade_red_bgr, "red rubber colour, BGR [DN]", c);
    a->Visit("blade_black_bgr", &blade_black_bgr, "black rubber colour, BGR [DN]", c);
    a->Visit("handle_bgr", &handle_bgr, "racket handle colour, BGR [DN]", c);
    a->Visit("distractor_bgr", &distractor_bgr, "colour of the ball-coloured distractors, BGR [DN]", c);
    a->Visit("ambient", &ambient, "ball shading: ambient part [1]", Limits::Range(0, 1));
    a->Visit("diffuse", &diffuse, "ball shading: light from above [1]", Limits::Range(0, 1));
    a->Visit("exposure_s", &exposure_s, "exposure time centred on the frame time [s]", Limits::Range(0, 0.05));
    a->Visit("motion_blur", &motion_blur, "blur the ball over the exposure");
    a->Visit("blur_step_px", &blur_step_px, "image distance between sub-exposure samples [pixel]", Limits::Range(0.01, 10));
    a->Visit("max_blur_samples", &max_blur_samples, "most sub-exposure samples", Limits::Range(1, 64));
    a->Visit("supersample", &supersample, "n x n coverage samples per ball pixel", Limits::Range(1, 8));
    a->Visit("figure_redraw_px", &figure_redraw_px, "redraw the opponent when it moved this far in the image [pixel]", Limits::Range(0, 100));
    a->Visit("noise_sigma", &noise_sigma, "sensor read noise sigma [DN]", Limits::Range(0, 40));
    a->Visit("gain_drift_per_sqrt_s", &gain_drift_per_sqrt_s, "random walk of the exposure gain [1/sqrt(s)]", Limits::Range(0, 1));
    a->Visit("gain_limit", &gain_limit, "largest |gain - 1| [1]", Limits::Range(0, 0.5));
    a->Visit("gain_band_rows", &gain_band_rows, "static rows re-exposed per frame [rows]", Limits::Range(1, 4096));
    a->Visit("scene_seed", &scene_seed, "seed of the room layout (clutter, static distractors)", Limits::Range(0, 2147483647));
    a->Visit("clutter_rectangles", &clutter_rectangles, "rectangles on the walls", Limits::Range(0, 400));
    a->Visit("static_distractors", &static_distractors, "static ball-coloured spots", Limits::Range(0, 100));
    a->Visit("moving_distractors", &moving_distractors, "orange wristband and shirt logo on the opponent");
    a->Visit("draw_opponent", &draw_opponent, "draw the opponent's figure and racket");
    a->Visit("frame_drop_probability", &frame_drop_probability, "probability that a frame is dropped [1]", Limits::Range(0, 1));
    a->Visit("dead_after_s", &dead_after_s, "sim time after which the camera delivers nothing, < 0: never [s]", Limits::Range(-1, 1e9));
  }
};

}  // namespace ttbot::sim
