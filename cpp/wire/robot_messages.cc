#include "wire/robot_messages.h"

namespace ttbot::wire {

void FillBallDetections(double t, int camera, int64_t frame_seq, const perception::CameraCandidates& c,
                        ttbot_msgs::ball_detections_t* m) {
  const int n = c.n;
  m->utime = ToUtime(t);
  m->camera_id = static_cast<int16_t>(camera);
  m->frame_seq = frame_seq;
  m->n = static_cast<int16_t>(n);
  m->u.resize(n);
  m->v.resize(n);
  m->radius_px.resize(n);
  m->score.resize(n);
  for (int k = 0; k < n; ++k) {
    const perception::BallDetection& d = c.detections[k];
    m->u[k] = d.pixel.x();
    m->v[k] = d.pixel.y();
    m->radius_px[k] = d.radius_px;
    m->score[k] = d.score;
  }
}

void FillBallPosition(double t, const Eigen::Vector3d& p, int camera_mask, double rms_px, double sigma,
                      ttbot_msgs::ball_position_t* m) {
  const double s2 = sigma * sigma;
  m->utime = ToUtime(t);
  CopyVec3(p, m->pos);
  for (int i = 0; i < 9; ++i) m->cov[i] = i % 4 == 0 ? s2 : 0.0;
  m->camera_mask = static_cast<int16_t>(camera_mask);
  m->reprojection_error_px = rms_px;
}

void FillBallState(double t, const perception::BallEstimate& s, int8_t source, int32_t flight_id,
                   ttbot_msgs::ball_state_t* m) {
  m->utime = ToUtime(t);
  CopyVec3(s.pos, m->pos);
  CopyVec3(s.vel, m->vel);
  CopyVec3(s.spin, m->spin);  // zeros without spin estimation
  for (int i = 0; i < 36; ++i) m->cov[i] = s.cov(i / 6, i % 6);
  m->status = ttbot_msgs::ball_state_t::STATUS_TRACKING;
  m->source = source;
  m->flight_id = flight_id;
}

void FillStrikePlan(double t, const planning::StrikePlan& plan, ttbot_msgs::strike_plan_t* m) {
  m->utime = ToUtime(t);
  m->plan_id = plan.plan_id;
  m->flight_id = plan.flight_id;
  m->preparation_pose = static_cast<int8_t>(plan.pose);
  m->hit_utime = ToUtime(plan.hit_time);
  CopyVec3(plan.hit_pos, m->hit_pos);
  CopyVec3(plan.ball_vel_in, m->ball_vel_in);
  CopyVec3(plan.racket_normal, m->racket_normal);
  CopyVec3(plan.racket_vel, m->racket_vel);
  for (int j = 0; j < 7; ++j) {
    m->q_hit[j] = plan.hit_state.q[j];
    m->qd_hit[j] = plan.hit_state.qd[j];
  }
  m->feasible = plan.feasible;
  m->safe = plan.safe;
  m->reason.assign(plan.reason);
  m->learned_selector = plan.learned_selector;
  m->selector_mu = plan.learned_selector ? plan.selection.mu : 0.0;
  m->selector_confidence = plan.learned_selector ? plan.selection.confidence : 0.0;
  m->selector_var = plan.learned_selector ? plan.selection.var : 0.0;
  m->selector_draw = plan.learned_selector ? plan.selection.draw : 0.0;
}

void FillRacketPose(const perception::RacketPoseEstimate& e, ttbot_msgs::racket_pose_t* m) {
  *m = ttbot_msgs::racket_pose_t{};
  m->utime = ToUtime(e.t);
  m->owner = ttbot_msgs::racket_pose_t::OWNER_OPPONENT;
  m->source = ttbot_msgs::racket_pose_t::SOURCE_VISION;
  CopyVec3(e.center, m->center);
  CopyVec3(e.normal, m->normal);
  CopyVec3(e.velocity, m->velocity);
  m->confidence = e.confidence;
  m->camera_mask = static_cast<int16_t>(e.camera_mask);
}

void FillTargetPrediction(int64_t utime, int32_t flight_id, int64_t racket_utime, int64_t ball_utime,
                          double time_since_swing, const prediction::TargetPrediction& p, const double* inputs, int n,
                          ttbot_msgs::target_prediction_t* m) {
  m->utime = utime;
  m->flight_id = flight_id;
  m->racket_utime = racket_utime;
  m->ball_utime = ball_utime;
  m->time_since_swing = time_since_swing;
  m->valid = p.valid;
  m->mean_x = p.mean_x;
  m->mean_z = p.mean_z;
  m->var_x = p.var_x;
  m->var_z = p.var_z;
  m->model_version = p.model_version;
  m->n_inputs = static_cast<int16_t>(n);
  m->inputs.assign(inputs, inputs + n);  // within the capacity reserved by the caller
}

}  // namespace ttbot::wire
