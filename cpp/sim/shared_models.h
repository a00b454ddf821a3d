#pragma once
// The simulated world is built on the robot's shared physical models (cpp/models/): its truth
// uses the same table, ball flight and contact, racket geometry and WAM description, with richer
// options on top (per-serve coefficients, swept contacts, the MuJoCo scene). Inside ttbot::sim
// they are named unqualified.

#include "models/ball_contact.h"
#include "models/ball_flight.h"
#include "models/ball_model.h"
#include "models/camera_config.h"
#include "models/mujoco_model.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"

namespace ttbot::sim {

using models::ApplyBallContact;
using models::BallCoefficients;
using models::BallState;
using models::CameraConfig;
using models::ContactResult;
using models::ContactSurface;
using models::FlightStepRk4;
using models::JointVector;
using models::MujocoModel;
using models::RacketGeometry;
using models::RigidPointVelocity;
using models::TableConfig;
using models::WamConfig;

}  // namespace ttbot::sim
