#pragma once
// How the opponent cameras' images look (imaging/opponent_camera_renderer.h): colours of the
// racket (ITTF: one side red, the other black), the opponent, the hall; clutter; sensor noise;
// frame drops and a camera that dies. Colours are 8-bit BGR.

#include <array>

#include "common/serialize.h"

namespace ttbot::sim {

struct OpponentImageConfig {
  using Bgr = std::array<double, 3>;
  Bgr red_rubber = {40, 35, 195};
  Bgr black_rubber = {30, 28, 28};
  Bgr blade_edge = {110, 170, 215};  ///< wood
  Bgr handle = {70, 125, 175};
  Bgr skin = {135, 165, 215};
  Bgr shirt = {150, 95, 40};
  Bgr table_top = {95, 55, 20};      ///< ITTF dark blue
  Bgr table_line = {235, 235, 235};
  Bgr net = {215, 215, 215};
  Bgr floor = {50, 62, 118};         ///< red-brown sports floor: a weak distractor by design
  Bgr barrier = {70, 50, 25};
  Bgr wall = {120, 118, 112};
  Bgr ball = {40, 140, 250};         ///< orange
  int clutter_objects = 40;          ///< posters, boxes, bags on the barriers, walls and floor
  double reddish_clutter_fraction = 0.3;
  double static_noise_sigma = 2.0;   ///< fixed pattern baked into the background [grey level]
  double noise_sigma = 3.0;          ///< per frame, where the scene changed [grey level]
  double drop_probability = 0.01;
  double dead_after_s = 1e9;         ///< the camera delivers nothing from this time on [s]
  int rim_points = 48;               ///< points on the blade's rim circle

  template <class A> void Serialize(A* a) {
    using common::Limits;
    const Limits c = Limits::Range(0, 255);
    a->Visit("red_rubber", &red_rubber, "racket face on the side of its normal [BGR]", c);
    a->Visit("black_rubber", &black_rubber, "racket face on the other side [BGR]", c);
    a->Visit("blade_edge", &blade_edge, "blade edge (wood) [BGR]", c);
    a->Visit("handle", &handle, "handle [BGR]", c);
    a->Visit("skin", &skin, "opponent's head, forearm and hand [BGR]", c);
    a->Visit("shirt", &shirt, "opponent's torso and upper arm [BGR]", c);
    a->Visit("table_top", &table_top, "table surface [BGR]", c);
    a->Visit("table_line", &table_line, "table lines [BGR]", c);
    a->Visit("net", &net, "net (drawn half transparent) [BGR]", c);
    a->Visit("floor", &floor, "hall floor [BGR]", c);
    a->Visit("barrier", &barrier, "court barriers [BGR]", c);
    a->Visit("wall", &wall, "hall walls [BGR]", c);
    a->Visit("ball", &ball, "ball [BGR]", c);
    a->Visit("clutter_objects", &clutter_objects, "coloured objects in the hall", Limits::Range(0, 500));
    a->Visit("reddish_clutter_fraction", &reddish_clutter_fraction, "share of them in racket-like reds",
             Limits::Range(0, 1));
    a->Visit("static_noise_sigma", &static_noise_sigma, "fixed noise pattern of the background [grey level]",
             Limits::Range(0, 50));
    a->Visit("noise_sigma", &noise_sigma, "per-frame sensor noise where the scene changed [grey level]",
             Limits::Range(0, 50));
    a->Visit("drop_probability", &drop_probability, "probability that a frame is dropped", Limits::Range(0, 1));
    a->Visit("dead_after_s", &dead_after_s, "the camera dies at this time [s]", Limits::Range(0, 1e9));
    a->Visit("rim_points", &rim_points, "points sampled on the blade's rim circle", Limits::Range(8, 256));
  }
};

}  // namespace ttbot::sim
