#include "sim/world/world.h"

#include <cmath>
#include <stdexcept>

#include "sim/world/scene_mjcf.h"

namespace ttbot::sim {
namespace {

Eigen::Quaterniond ToQuat(const mjtNum* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }

/// Angular velocity that takes q0 to q1 in dt (world frame).
Eigen::Vector3d AngularVelocity(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1, double dt) {
  Eigen::Quaterniond dq = q1 * q0.conjugate();
  if (dq.w() < 0) dq.coeffs() *= -1.0;  // shortest way round
  const Eigen::AngleAxisd aa(dq);
  return aa.axis() * (aa.angle() / dt);
}

Contact ContactOf(const ContactEvent& e) {
  switch (e.kind) {
    case ContactEvent::kTable: return Contact::kTable;
    case ContactEvent::kNet: return Contact::kNet;
    case ContactEvent::kFloor: return Contact::kFloor;
    case ContactEvent::kRacket:
      return e.racket_id == World::kRobotRacketId ? Contact::kRobotRacket : Contact::kOpponentRacket;
  }
  return Contact::kNone;
}

}  // namespace

World::World(const WorldConfig& config, double dt, uint64_t seed)
    : config_(config),
      dt_(dt),
      ball_sim_(config.table, config.racket),
      launcher_(config.launcher, config.ball, seed) {
  if (!(dt > 0.0) || dt > 0.01) throw std::invalid_argument("World: physics step must be in (0, 0.01] s");
  model_ = std::make_unique<MujocoModel>(BuildSceneMjcf(config_.table, config_.racket, config_.wam, config_.cameras, dt));
  data_ = mj_makeData(model_->model());
  const mjModel* m = model_->model();
  racket_site_ = model_->SiteId("racket_centre");
  ball_mocap_ = m->body_mocapid[model_->BodyId("ball")];
  opponent_mocap_ = m->body_mocapid[model_->BodyId("opponent_racket")];

  for (int j = 0; j < kinematics::kWamDof; ++j) data_->qpos[j] = config_.wam.awaiting_q[j];
  // Step() integrates with mj_step2 and then runs mj_step1 for the new state (Euler only), so
  // the position/velocity stages computed for reading the racket at t + dt are the ones the
  // next step integrates from: one kinematics pass per step instead of two.
  mj_step1(m, data_);
  ReadArm();
  robot_racket_ = ReadRobotRacket();

  const auto& o = config_.opponent_racket;
  Eigen::Vector3d n(o.idle_normal.data());
  if (n.norm() < 1e-9) throw std::invalid_argument("World: opponent_racket.idle_normal is zero");
  opponent_racket_.center = Eigen::Vector3d(o.idle_position.data());
  opponent_racket_.normal = n.normalized();
  opponent_racket_.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), opponent_racket_.normal);
  opponent_target_center_ = opponent_racket_.center;
  opponent_target_orientation_ = opponent_racket_.orientation;

  // Before the first serve the ball sits in the launcher's mouth, not simulated.
  next_serve_ = launcher_.NextServe();
  ball_.state = next_serve_.state;
  ball_.state.vel.setZero();
  ball_.state.spin.setZero();
  ball_.coefficients = config_.ball.nominal;
}

World::~World() { mj_deleteData(data_); }

void World::SetArmTorque(const Vector7d& tau) {
  for (int j = 0; j < kinematics::kWamDof; ++j) data_->ctrl[j] = tau[j];
}

void World::SetOpponentRacketTarget(const Eigen::Vector3d& center, const Eigen::Quaterniond& orientation) {
  opponent_target_center_ = center;
  opponent_target_orientation_ = orientation.normalized();
}

void World::ReadArm() {
  for (int j = 0; j < kinematics::kWamDof; ++j) {
    arm_.q[j] = data_->qpos[j];
    arm_.qd[j] = data_->qvel[j];
  }
}

RacketState World::ReadRobotRacket() const {
  RacketState r;
  r.center = Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * racket_site_);
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(data_->site_xmat + 9 * racket_site_);
  r.orientation = Eigen::Quaterniond(Eigen::Matrix3d(R));
  r.normal = R.col(2);
  return r;
}

void World::StartFlight(const Serve& serve) {
  ball_sim_.SetCoefficients(serve.coefficients);
  ball_sim_.Reset(serve.state);
  ball_.state = serve.state;
  ball_.coefficients = serve.coefficients;
  ++ball_.flight_id;
  ball_.in_play = true;
  ball_.last_contact = Contact::kNone;
}

void World::ServeNow() {
  sim::Serve s = launcher_.NextServe();
  s.time = time();
  StartFlight(s);
}

void World::SetBall(const BallState& state, const BallCoefficients& coefficients) {
  sim::Serve s;
  s.time = time();
  s.state = state;
  s.coefficients = coefficients;
  StartFlight(s);
}

bool World::TruthPlaneCrossing(double plane_x, double horizon_s, double* t, Eigen::Vector3d* pos,
                               Eigen::Vector3d* vel, int* robot_half_bounces) const {
  if (ball_.flight_id == 0) return false;
  BallSimulator sim = ball_sim_;
  BallState prev = sim.state();
  int bounces = 0;
  ContactEvent events[4];
  for (double tau = 0.0; tau < horizon_s; tau += dt_) {
    const int n = sim.Step(dt_, nullptr, 0, events, 4);
    for (int k = 0; k < n; ++k) bounces += events[k].kind == ContactEvent::kTable && events[k].pos.x() < 0.0;
    if (robot_half_bounces) *robot_half_bounces = bounces;
    const BallState& cur = sim.state();
    double a = 0.0;
    if (CrossesPlane(prev, cur, plane_x, &a)) {
      *t = time() + tau + a * dt_;
      *pos = prev.pos + a * (cur.pos - prev.pos);
      *vel = prev.vel + a * (cur.vel - prev.vel);
      return true;
    }
    prev = cur;
  }
  return false;
}

void World::CountContacts(const ContactEvent* events, int n) {
  for (int i = 0; i < n; ++i) {
    const Contact c = ContactOf(events[i]);
    ++contact_counts_[static_cast<int>(c)];
    ball_.last_contact = c;
    if (c == Contact::kFloor) ball_.in_play = false;
  }
  ball_.state = ball_sim_.state();
}

void World::StepBallAlone() {
  if (ball_.flight_id > 0) {
    ContactEvent events[8];
    CountContacts(events, ball_sim_.Step(dt_, nullptr, 0, events, 8));
  }
  ++steps_;
}

void World::Step() {
  const mjModel* m = model_->model();
  const RacketState robot0 = robot_racket_;
  const RacketState opponent0 = opponent_racket_;

  // Arm: one MuJoCo step under the held torques (mj_step1 of the current state ran at the end
  // of the previous step; actuation only enters in mj_step2), then the racket pose at t + dt.
  const ArmPushConfig& push = config_.arm_push;
  const bool pushed = push.at_s >= 0 && time() >= push.at_s && time() < push.at_s + push.duration_s;
  data_->qfrc_applied[push.joint] = pushed ? push.torque : 0.0;
  mj_step2(m, data_);
  mj_step1(m, data_);
  ReadArm();
  robot_racket_ = ReadRobotRacket();
  robot_racket_.velocity = (robot_racket_.center - robot0.center) / dt_;
  robot_racket_.angular_velocity = AngularVelocity(robot0.orientation, robot_racket_.orientation, dt_);

  // Opponent racket: a mocap body that moves to its target over this step.
  opponent_racket_.center = opponent_target_center_;
  opponent_racket_.orientation = opponent_target_orientation_;
  opponent_racket_.normal = opponent_racket_.orientation * Eigen::Vector3d::UnitZ();
  opponent_racket_.velocity = (opponent_racket_.center - opponent0.center) / dt_;
  opponent_racket_.angular_velocity = AngularVelocity(opponent0.orientation, opponent_racket_.orientation, dt_);
  for (int i = 0; i < 3; ++i) data_->mocap_pos[3 * opponent_mocap_ + i] = opponent_racket_.center[i];
  const Eigen::Quaterniond& qo = opponent_racket_.orientation;
  mjtNum* mq = data_->mocap_quat + 4 * opponent_mocap_;
  mq[0] = qo.w(); mq[1] = qo.x(); mq[2] = qo.y(); mq[3] = qo.z();

  // Ball: swept against the table, net, floor and both rackets moving over [t, t + dt].
  if (ball_.flight_id > 0) {
    RacketMotion rackets[2];
    const RacketState* from[2] = {&robot0, &opponent0};
    const RacketState* to[2] = {&robot_racket_, &opponent_racket_};
    for (int i = 0; i < 2; ++i) {
      rackets[i].center0 = from[i]->center;
      rackets[i].center1 = to[i]->center;
      rackets[i].orient0 = from[i]->orientation;
      rackets[i].orient1 = to[i]->orientation;
      rackets[i].velocity = to[i]->velocity;
      rackets[i].angular_velocity = to[i]->angular_velocity;
      rackets[i].id = i;
    }
    ContactEvent events[8];
    const int n = robot_racket_solid_ ? ball_sim_.Step(dt_, rackets, 2, events, 8)
                                      : ball_sim_.Step(dt_, rackets + 1, 1, events, 8);
    CountContacts(events, n);
  }
  for (int i = 0; i < 3; ++i) data_->mocap_pos[3 * ball_mocap_ + i] = ball_.state.pos[i];

  ++steps_;
  // Launcher: serves fall on their drawn times while serving; a paused launcher keeps its
  // schedule moving so that resuming does not fire a backlog of serves.
  if (time() + 1e-12 >= next_serve_.time) {
    if (serving_) StartFlight(next_serve_);
    next_serve_ = launcher_.NextServe();
  }
}

}  // namespace ttbot::sim
