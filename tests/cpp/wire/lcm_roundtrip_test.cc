// Every message type of msgs/*.lcm, filled with distinct non-default values (variable-length
// arrays and strings included), goes out and comes back through lcm-cpp on memq:// and must
// decode equal, field by field. The encoded size is checked against the layout written out by
// hand from the .lcm file, and the fingerprint against its recorded value: both change only
// when a message definition changes, which breaks every recorded log, so that must be a
// deliberate edit of this file too. "Every" is checked: the structs declared in the files of
// msgs/ (the folder listed at run time) must be exactly the types that have a case here.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <ttbot_msgs/ball_detections_t.hpp>
#include <ttbot_msgs/ball_position_t.hpp>
#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/ball_truth_t.hpp>
#include <ttbot_msgs/control_command_t.hpp>
#include <ttbot_msgs/fault_t.hpp>
#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/decision_t.hpp>
#include <ttbot_msgs/gp_target_model_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/opponent_stroke_t.hpp>
#include <ttbot_msgs/policy_model_t.hpp>
#include <ttbot_msgs/striking_model_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>
#include <ttbot_msgs/racket_tracker_model_t.hpp>
#include <ttbot_msgs/rally_t.hpp>
#include <ttbot_msgs/robot_command_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>
#include <ttbot_msgs/strike_plan_t.hpp>
#include <ttbot_msgs/stroke_result_t.hpp>
#include <ttbot_msgs/target_prediction_t.hpp>

namespace ttbot::wire {
namespace {

using namespace ttbot_msgs;

// Distinct values per array element (k) and per field (base), so a swapped or shifted field
// cannot decode equal by accident.
template <typename A>
void Ramp(A* a, double base) {
  for (size_t k = 0; k < sizeof(*a) / sizeof((*a)[0]); ++k) (*a)[k] = base + 0.25 * k;
}
std::vector<double> RampVec(int n, double base) {
  std::vector<double> v(n);
  for (int k = 0; k < n; ++k) v[k] = base - 1.5 * k;
  return v;
}

#define EXPECT_FIELD(f) EXPECT_EQ(got.f, want.f) << #f
#define EXPECT_ARRAY(f)                                                                  \
  for (size_t k = 0; k < sizeof(want.f) / sizeof(want.f[0]); ++k)                        \
    EXPECT_EQ(got.f[k], want.f[k]) << #f "[" << k << "]"

// --- one Fill / ExpectEqual / EncodedSize / kFingerprint per type -----------------------

void Fill(ball_detections_t* m) {
  m->utime = 1'700'000'000'000'001;
  m->camera_id = 3;
  m->frame_seq = 987'654'321;
  m->n = 3;
  m->u = RampVec(3, 640.5);
  m->v = RampVec(3, 360.25);
  m->radius_px = RampVec(3, 7.5);
  m->score = {0.9, 0.5, 0.125};
}
void ExpectEqual(const ball_detections_t& got, const ball_detections_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(camera_id); EXPECT_FIELD(frame_seq); EXPECT_FIELD(n);
  EXPECT_FIELD(u); EXPECT_FIELD(v); EXPECT_FIELD(radius_px); EXPECT_FIELD(score);
}
int EncodedSize(const ball_detections_t& m) { return 8 + 8 + 2 + 8 + 2 + 4 * m.n * 8; }
constexpr uint64_t Fingerprint(const ball_detections_t*) { return 0xf5995011ceb2b149ull; }

void Fill(ball_position_t* m) {
  m->utime = 1'700'000'000'000'002;
  Ramp(&m->pos, -0.75);
  Ramp(&m->cov, 1e-4);
  m->camera_mask = 0b1011;
  m->reprojection_error_px = 0.375;
}
void ExpectEqual(const ball_position_t& got, const ball_position_t& want) {
  EXPECT_FIELD(utime); EXPECT_ARRAY(pos); EXPECT_ARRAY(cov); EXPECT_FIELD(camera_mask);
  EXPECT_FIELD(reprojection_error_px);
}
int EncodedSize(const ball_position_t&) { return 8 + 8 + 3 * 8 + 9 * 8 + 2 + 8; }
constexpr uint64_t Fingerprint(const ball_position_t*) { return 0x3014ba6b6a96be86ull; }

void Fill(ball_state_t* m) {
  m->utime = 1'700'000'000'000'003;
  Ramp(&m->pos, 1.25);
  Ramp(&m->vel, -4.5);
  Ramp(&m->spin, 30.0);
  Ramp(&m->cov, 2e-3);
  m->status = ball_state_t::STATUS_TRACKING;
  m->source = ball_state_t::SOURCE_KALMAN;
  m->flight_id = 41;
}
void ExpectEqual(const ball_state_t& got, const ball_state_t& want) {
  EXPECT_FIELD(utime); EXPECT_ARRAY(pos); EXPECT_ARRAY(vel); EXPECT_ARRAY(spin);
  EXPECT_ARRAY(cov); EXPECT_FIELD(status); EXPECT_FIELD(source); EXPECT_FIELD(flight_id);
}
int EncodedSize(const ball_state_t&) { return 8 + 8 + 3 * 3 * 8 + 36 * 8 + 1 + 1 + 4; }
constexpr uint64_t Fingerprint(const ball_state_t*) { return 0xb4c9023221ff9345ull; }

void Fill(ball_truth_t* m) {
  m->utime = 1'700'000'000'000'004;
  Ramp(&m->pos, -1.0);
  Ramp(&m->vel, 5.5);
  Ramp(&m->spin, -120.0);
  m->flight_id = 7;
  m->in_play = true;
  m->last_contact = ball_truth_t::CONTACT_OPPONENT_RACKET;
  m->k_drag = 0.1234;
  m->k_magnus = 0.0567;
}
void ExpectEqual(const ball_truth_t& got, const ball_truth_t& want) {
  EXPECT_FIELD(utime); EXPECT_ARRAY(pos); EXPECT_ARRAY(vel); EXPECT_ARRAY(spin);
  EXPECT_FIELD(flight_id); EXPECT_FIELD(in_play); EXPECT_FIELD(last_contact);
  EXPECT_FIELD(k_drag); EXPECT_FIELD(k_magnus);
}
int EncodedSize(const ball_truth_t&) { return 8 + 8 + 3 * 3 * 8 + 4 + 1 + 1 + 8 + 8; }
constexpr uint64_t Fingerprint(const ball_truth_t*) { return 0x3446c08e09b0f255ull; }

void Fill(control_command_t* m) {
  m->utime = 1'700'000'000'000'005;
  m->command = control_command_t::SERVE;
}
void ExpectEqual(const control_command_t& got, const control_command_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(command);
}
int EncodedSize(const control_command_t&) { return 8 + 8 + 1; }
constexpr uint64_t Fingerprint(const control_command_t*) { return 0x622b926a802c232dull; }

void Fill(fault_t* m) {
  m->utime = 1'700'000'000'000'015;
  m->active = true;
  m->fault = fault_t::FAULT_JOINT_VELOCITY;
  m->name = "joint_velocity";
  m->index = 4;
  m->value = -41.75;
  m->limit = 40.0;
  m->fault_utime = 1'700'000'000'000'014;
  m->count = 3;
}
void ExpectEqual(const fault_t& got, const fault_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(active); EXPECT_FIELD(fault); EXPECT_FIELD(name); EXPECT_FIELD(index);
  EXPECT_FIELD(value); EXPECT_FIELD(limit); EXPECT_FIELD(fault_utime); EXPECT_FIELD(count);
}
int EncodedSize(const fault_t& m) { return 8 + 8 + 1 + 1 + 4 + static_cast<int>(m.name.size()) + 1 + 2 + 8 + 8 + 8 + 4; }
constexpr uint64_t Fingerprint(const fault_t*) { return 0xff93a7bc164d4e13ull; }

void Fill(loop_stats_t* m) {
  m->utime = 1'700'000'000'000'006;
  m->sim_time_s = 12.5;
  m->wall_time_s = 12.625;
  m->clock_mode = loop_stats_t::CLOCK_MODE_FAST;
  m->n_tasks = 3;
  m->name = {"control", "ball_cameras", "physics"};
  m->rate_hz = {500.0, 200.0, 1000.0};
  m->ticks = {6250, 2500, 12500};
  m->period_error_mean_ms = RampVec(3, 0.01);
  m->period_error_p99_ms = RampVec(3, 0.05);
  m->period_error_max_ms = RampVec(3, 0.25);
  m->exec_time_mean_ms = RampVec(3, 0.3);
  m->exec_time_max_ms = RampVec(3, 0.9);
  m->missed = {1, 0, 2};
  m->dropped_messages = 17;
  m->n_inputs = 2;
  m->input_channel = {"TT_CONTROL", "TT_MODEL_RACKET_TRACKER"};
  m->input_received = {100005, 42};
  m->input_refused = {100000, 7};
}
void ExpectEqual(const loop_stats_t& got, const loop_stats_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(sim_time_s); EXPECT_FIELD(wall_time_s);
  EXPECT_FIELD(clock_mode); EXPECT_FIELD(n_tasks); EXPECT_FIELD(name); EXPECT_FIELD(rate_hz);
  EXPECT_FIELD(ticks); EXPECT_FIELD(period_error_mean_ms); EXPECT_FIELD(period_error_p99_ms);
  EXPECT_FIELD(period_error_max_ms); EXPECT_FIELD(exec_time_mean_ms);
  EXPECT_FIELD(exec_time_max_ms); EXPECT_FIELD(missed); EXPECT_FIELD(dropped_messages);
  EXPECT_FIELD(n_inputs); EXPECT_FIELD(input_channel); EXPECT_FIELD(input_received);
  EXPECT_FIELD(input_refused);
}
int StringsSize(const std::vector<std::string>& v) {
  int n = 0;  // each string: int32 length, bytes, NUL
  for (const std::string& s : v) n += 4 + static_cast<int>(s.size()) + 1;
  return n;
}
int EncodedSize(const loop_stats_t& m) {
  return 8 + 8 + 8 + 8 + 1 + 2 + StringsSize(m.name) + 8 * m.n_tasks * 8 + 8 + 2 + StringsSize(m.input_channel) +
         2 * m.n_inputs * 8;
}
constexpr uint64_t Fingerprint(const loop_stats_t*) { return 0xfa2d6d9d93855819ull; }

void Fill(racket_pose_t* m) {
  m->utime = 1'700'000'000'000'007;
  m->owner = racket_pose_t::OWNER_OPPONENT;
  m->source = racket_pose_t::SOURCE_VISION;
  Ramp(&m->center, 1.5);
  Ramp(&m->normal, -0.5);
  Ramp(&m->velocity, 3.0);
  m->confidence = 0.875;
  m->camera_mask = 0b110;
  m->model_version = 1'700'000'000'123'456;
}
void ExpectEqual(const racket_pose_t& got, const racket_pose_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(owner); EXPECT_FIELD(source); EXPECT_ARRAY(center);
  EXPECT_ARRAY(normal); EXPECT_ARRAY(velocity); EXPECT_FIELD(confidence);
  EXPECT_FIELD(camera_mask); EXPECT_FIELD(model_version);
}
int EncodedSize(const racket_pose_t&) { return 8 + 8 + 1 + 1 + 3 * 3 * 8 + 8 + 2 + 8; }
constexpr uint64_t Fingerprint(const racket_pose_t*) { return 0xd7280635f137d066ull; }

void Fill(robot_command_t* m) {
  m->utime = 1'700'000'000'000'008;
  m->mode = robot_command_t::MODE_TRACK;
  Ramp(&m->torque, -7.0);
  Ramp(&m->q_des, 0.1);
  Ramp(&m->qd_des, -2.0);
  Ramp(&m->qdd_des, 15.0);
}
void ExpectEqual(const robot_command_t& got, const robot_command_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(mode); EXPECT_ARRAY(torque); EXPECT_ARRAY(q_des); EXPECT_ARRAY(qd_des);
  EXPECT_ARRAY(qdd_des);
}
int EncodedSize(const robot_command_t&) { return 8 + 8 + 1 + 4 * 7 * 8; }
constexpr uint64_t Fingerprint(const robot_command_t*) { return 0xb3a5fd79c56a328aull; }  // with torque[7]; the Python lcm-gen output agrees

void Fill(robot_state_t* m) {
  m->utime = 1'700'000'000'000'009;
  Ramp(&m->q, -0.3);
  Ramp(&m->qd, 1.1);
  Ramp(&m->torque, 25.0);
  Ramp(&m->q_des, -0.2);
  Ramp(&m->qd_des, 0.9);
  m->phase = robot_state_t::PHASE_HITTING;
  m->fault_flags = robot_state_t::FAULT_TORQUE_SATURATED | robot_state_t::FAULT_UNSAFE_PLAN;
  Ramp(&m->racket_pos, -1.25);
  Ramp(&m->racket_normal, 0.125);
}
void ExpectEqual(const robot_state_t& got, const robot_state_t& want) {
  EXPECT_FIELD(utime); EXPECT_ARRAY(q); EXPECT_ARRAY(qd); EXPECT_ARRAY(torque);
  EXPECT_ARRAY(q_des); EXPECT_ARRAY(qd_des); EXPECT_FIELD(phase); EXPECT_FIELD(fault_flags);
  EXPECT_ARRAY(racket_pos); EXPECT_ARRAY(racket_normal);
}
int EncodedSize(const robot_state_t&) { return 8 + 8 + 5 * 7 * 8 + 1 + 4 + 2 * 3 * 8; }
constexpr uint64_t Fingerprint(const robot_state_t*) { return 0xa0c99189fa501580ull; }

void Fill(strike_plan_t* m) {
  m->utime = 1'700'000'000'000'010;
  m->plan_id = 12;
  m->flight_id = 41;
  m->preparation_pose = strike_plan_t::POSE_BACKHAND;
  m->hit_utime = 1'700'000'000'400'000;
  Ramp(&m->hit_pos, -1.4);
  Ramp(&m->ball_vel_in, -3.5);
  Ramp(&m->racket_normal, 0.6);
  Ramp(&m->racket_vel, 2.25);
  Ramp(&m->q_hit, 0.4);
  Ramp(&m->qd_hit, -1.75);
  m->feasible = true;
  m->safe = false;
  m->reason = "joint 4 velocity over limit";
  m->learned_selector = true;
  m->selector_mu = 0.625;
  m->selector_confidence = 0.875;
  m->selector_var = 0.015625;
  m->selector_draw = 0.71875;
}
void ExpectEqual(const strike_plan_t& got, const strike_plan_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(plan_id); EXPECT_FIELD(flight_id);
  EXPECT_FIELD(preparation_pose); EXPECT_FIELD(hit_utime); EXPECT_ARRAY(hit_pos);
  EXPECT_ARRAY(ball_vel_in); EXPECT_ARRAY(racket_normal); EXPECT_ARRAY(racket_vel);
  EXPECT_ARRAY(q_hit); EXPECT_ARRAY(qd_hit); EXPECT_FIELD(feasible); EXPECT_FIELD(safe);
  EXPECT_FIELD(reason); EXPECT_FIELD(learned_selector); EXPECT_FIELD(selector_mu);
  EXPECT_FIELD(selector_confidence); EXPECT_FIELD(selector_var); EXPECT_FIELD(selector_draw);
}
int EncodedSize(const strike_plan_t& m) {
  return 8 + 8 + 4 + 4 + 1 + 8 + 4 * 3 * 8 + 2 * 7 * 8 + 1 + 1 +
         (4 + static_cast<int>(m.reason.size()) + 1) + 1 + 4 * 8;
}
constexpr uint64_t Fingerprint(const strike_plan_t*) { return 0xf85a502e8f5e418full; }

void Fill(stroke_result_t* m) {
  m->utime = 1'700'000'000'000'011;
  m->flight_id = 41;
  m->truth_flight_id = 43;
  m->hit = true;
  m->over_net = true;
  m->landed = false;
  m->on_opponent_half = true;
  m->landing[0] = 0.85;
  m->landing[1] = -0.3;
  m->min_distance = 0.0125;
  m->reward_valid = true;
  m->reward = 0.625;
  m->reward_pos = 0.75;
  m->reward_vel = 0.5;
  m->reward_samples = 37;
  m->reward_utime = 1'700'000'000'400'003;
  m->truth_reward = 0.375;
  m->truth_reward_pos = 0.25;
  m->truth_reward_vel = 0.125;
  m->truth_reward_samples = 39;
  m->hit_utime = 1'700'000'000'400'001;
}
void ExpectEqual(const stroke_result_t& got, const stroke_result_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(flight_id); EXPECT_FIELD(truth_flight_id); EXPECT_FIELD(hit); EXPECT_FIELD(over_net);
  EXPECT_FIELD(landed); EXPECT_FIELD(on_opponent_half); EXPECT_ARRAY(landing);
  EXPECT_FIELD(min_distance); EXPECT_FIELD(reward_valid); EXPECT_FIELD(reward); EXPECT_FIELD(reward_pos);
  EXPECT_FIELD(reward_vel); EXPECT_FIELD(reward_samples); EXPECT_FIELD(reward_utime); EXPECT_FIELD(truth_reward);
  EXPECT_FIELD(truth_reward_pos); EXPECT_FIELD(truth_reward_vel); EXPECT_FIELD(truth_reward_samples);
  EXPECT_FIELD(hit_utime);
}
int EncodedSize(const stroke_result_t&) { return 8 + 8 + 4 + 4 + 4 * 1 + 2 * 8 + 4 * 8 + 8 + 1 + 4 + 8 + 3 * 8 + 4; }
// With the robot's own and the truth reward; the Python lcm-gen output agrees.
constexpr uint64_t Fingerprint(const stroke_result_t*) { return 0xe3d4fea8eb5904b1ull; }

void Fill(decision_t* m) {
  m->utime = 1'700'000'000'000'014;
  m->observation_utime = 1'700'000'000'000'004;
  m->flight_id = 41;
  m->step_source = decision_t::SOURCE_RACKET_FRAME;
  m->n_state = decision_t::STATE_SIZE;
  m->state = RampVec(decision_t::STATE_SIZE, -1.5);
  m->action = decision_t::ACTION_BACKHAND;
  m->applied = true;
  m->explore = true;
  m->policy_version = 1'700'000'000'600'000;
}
void ExpectEqual(const decision_t& got, const decision_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(observation_utime); EXPECT_FIELD(flight_id); EXPECT_FIELD(step_source);
  EXPECT_FIELD(n_state);
  EXPECT_FIELD(state); EXPECT_FIELD(action); EXPECT_FIELD(applied); EXPECT_FIELD(explore);
  EXPECT_FIELD(policy_version);
}
int EncodedSize(const decision_t& m) { return 8 + 8 + 8 + 4 + 1 + 2 + 8 * m.n_state + 1 + 1 + 1 + 8; }
constexpr uint64_t Fingerprint(const decision_t*) { return 0x0a3f71229ab2fd0full; }  // the Python lcm-gen output agrees

void Fill(model_status_t* m) {
  m->utime = 1'700'000'000'000'012;
  m->kind = model_status_t::KIND_RACKET_TRACKER;
  m->version = 1'700'000'000'500'000;
  m->accepted = false;
  m->reason = "checksum 0x1234 does not match the payload's 0xcbf43926";
  m->active_version = 1'700'000'000'400'000;
}
void ExpectEqual(const model_status_t& got, const model_status_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(kind); EXPECT_FIELD(version); EXPECT_FIELD(accepted);
  EXPECT_FIELD(reason); EXPECT_FIELD(active_version);
}
int EncodedSize(const model_status_t& m) {
  return 8 + 8 + 1 + 8 + 1 + (4 + static_cast<int>(m.reason.size()) + 1) + 8;
}
constexpr uint64_t Fingerprint(const model_status_t*) { return 0x030578a12ea66e4aull; }

void Fill(opponent_stroke_t* m) {
  m->utime = 1'700'000'000'000'013;
  m->stroke_id = 23;
  m->rally_id = 9;
  m->flight_id = 31;
  m->player_index = 2;
  m->player = "C";
  m->start_utime = 1'700'000'000'100'000;
  m->forward_utime = 1'700'000'000'250'000;
  m->contact_utime = 1'700'000'000'400'000;
  m->late_change = true;
  m->change_utime = 1'700'000'000'300'000;
  Ramp(&m->first_target, -0.4);
  Ramp(&m->target, 0.3);
  m->target_region = opponent_stroke_t::REGION_BACKHAND;
  m->hit = true;
  m->has_true_hit = true;
  Ramp(&m->true_hit, -1.6);
  Ramp(&m->true_hit_vel, -5.25);
  m->true_hit_utime = 1'700'000'001'100'000;
  Ramp(&m->ball_pos, 1.7);
  Ramp(&m->ball_vel, -7.5);
  m->ball_utime = 1'700'000'000'401'000;
  Ramp(&m->ball_spin, 12.5);
  Ramp(&m->ball_coefficients, 0.25);
}
void ExpectEqual(const opponent_stroke_t& got, const opponent_stroke_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(stroke_id); EXPECT_FIELD(rally_id); EXPECT_FIELD(flight_id);
  EXPECT_FIELD(player_index); EXPECT_FIELD(player); EXPECT_FIELD(start_utime);
  EXPECT_FIELD(forward_utime); EXPECT_FIELD(contact_utime); EXPECT_FIELD(late_change);
  EXPECT_FIELD(change_utime); EXPECT_ARRAY(first_target); EXPECT_ARRAY(target);
  EXPECT_FIELD(target_region); EXPECT_FIELD(hit); EXPECT_FIELD(has_true_hit);
  EXPECT_ARRAY(true_hit); EXPECT_ARRAY(true_hit_vel); EXPECT_FIELD(true_hit_utime);
  EXPECT_ARRAY(ball_pos); EXPECT_ARRAY(ball_vel); EXPECT_FIELD(ball_utime); EXPECT_ARRAY(ball_spin);
  EXPECT_ARRAY(ball_coefficients);
}
int EncodedSize(const opponent_stroke_t& m) {
  return 8 + 8 + 3 * 4 + 1 + (4 + static_cast<int>(m.player.size()) + 1) + 3 * 8 + 1 + 8 + 2 * 2 * 8 + 1 + 1 + 1 +
         2 * 3 * 8 + 8 + 2 * 3 * 8 + 8 + 3 * 8 + 13 * 8;
}
constexpr uint64_t Fingerprint(const opponent_stroke_t*) { return 0x010036cc295eb55aull; }

void Fill(racket_tracker_model_t* m) {
  m->utime = 1'700'000'000'000'014;
  m->kind = model_status_t::KIND_RACKET_TRACKER;
  m->version = 1'700'000'000'600'000;
  m->checksum = 0xcbf43926;
  m->n_bins = 3;
  m->palette = {{10.0, 0.5, 0.25}, {120.0, 0.75, 0.5}, {355.5, 0.125, 0.875}};
  m->alpha = RampVec(3, 4.5);
  m->beta[0] = -0.05;
  m->beta[1] = -0.0625;
  m->window_px = 32;
  m->step_px = 4;
  m->max_displacement_px = 24;
  m->colour_threshold = 1.5;
  m->confidence_radius_px = 8.0;
}
void ExpectEqual(const racket_tracker_model_t& got, const racket_tracker_model_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(kind); EXPECT_FIELD(version); EXPECT_FIELD(checksum);
  EXPECT_FIELD(n_bins); EXPECT_FIELD(palette); EXPECT_FIELD(alpha); EXPECT_ARRAY(beta);
  EXPECT_FIELD(window_px); EXPECT_FIELD(step_px); EXPECT_FIELD(max_displacement_px);
  EXPECT_FIELD(colour_threshold); EXPECT_FIELD(confidence_radius_px);
}
int EncodedSize(const racket_tracker_model_t& m) {
  return 8 + 8 + 1 + 8 + 8 + 4 + m.n_bins * 3 * 8 + m.n_bins * 8 + 2 * 8 + 3 * 4 + 2 * 8;
}
constexpr uint64_t Fingerprint(const racket_tracker_model_t*) { return 0x096de5a0a8582b6eull; }

void Fill(gp_target_model_t* m) {
  m->utime = 1'700'000'000'000'017;
  m->kind = model_status_t::KIND_GP;
  m->version = 1'700'000'000'700'000;
  m->checksum = 0x1234abcd;
  m->feature_set = gp_target_model_t::FEATURES_STROKE;
  m->n_inputs = 3;  // small: the encoding, not the model's checks, is under test
  m->n_train = 4;
  m->n_inducing = 2;
  m->n_blocks = 2;
  m->n_strokes = 9;
  m->input_mean = RampVec(3, 0.5);
  m->input_scale = RampVec(3, 1.5);
  m->train_u = {RampVec(3, -1.0), RampVec(3, -0.5), RampVec(3, 0.25), RampVec(3, 2.0)};
  m->block_of = {0, 1, 1, 0};
  m->block_scale = RampVec(3, 2.5);
  m->block_center = {RampVec(3, -0.75), RampVec(3, 1.125)};
  m->inducing_u = {RampVec(3, -0.375), RampVec(3, 0.625)};
  m->target_mean[0] = 0.125;
  m->target_mean[1] = 0.875;
  m->train_y = {RampVec(4, 0.1), RampVec(4, 0.9)};
  m->length_scale = {RampVec(3, 2.0), RampVec(3, 3.0)};
  m->signal_var[0] = 0.05;
  m->signal_var[1] = 0.04;
  m->noise_var[0] = 5e-4;
  m->noise_var[1] = 4e-4;
  m->jitter = 1e-8;
  m->n_var_bins = 2;
  m->phase_bias = 0.25;
  m->phase_weights = RampVec(3, 0.01);
  m->var_bin_start = RampVec(2, 0.1);
  m->var_scale = {RampVec(2, 0.7), RampVec(2, 1.3)};
}
void ExpectEqual(const gp_target_model_t& got, const gp_target_model_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(kind); EXPECT_FIELD(version); EXPECT_FIELD(checksum);
  EXPECT_FIELD(feature_set); EXPECT_FIELD(n_inputs); EXPECT_FIELD(n_train); EXPECT_FIELD(n_inducing);
  EXPECT_FIELD(n_blocks); EXPECT_FIELD(n_strokes); EXPECT_FIELD(input_mean); EXPECT_FIELD(input_scale);
  EXPECT_FIELD(train_u); EXPECT_FIELD(block_of); EXPECT_FIELD(block_scale); EXPECT_FIELD(block_center);
  EXPECT_FIELD(inducing_u); EXPECT_ARRAY(target_mean); EXPECT_FIELD(train_y); EXPECT_FIELD(length_scale);
  EXPECT_ARRAY(signal_var); EXPECT_ARRAY(noise_var); EXPECT_FIELD(jitter);
  EXPECT_FIELD(n_var_bins); EXPECT_FIELD(phase_bias); EXPECT_FIELD(phase_weights); EXPECT_FIELD(var_bin_start);
  EXPECT_FIELD(var_scale);
}
int EncodedSize(const gp_target_model_t& m) {
  const int d = m.n_inputs, n = m.n_train;
  return 8 + 8 + 1 + 8 + 8 + 1 + 5 * 4 + 2 * d * 8 + n * d * 8 + n * 4 + d * 8 + m.n_blocks * d * 8 +
         m.n_inducing * d * 8 + 2 * 8 + 2 * n * 8 + 2 * d * 8 + 2 * 8 + 2 * 8 + 8 +
         4 + 8 + d * 8 + m.n_var_bins * 8 + 2 * m.n_var_bins * 8;
}
constexpr uint64_t Fingerprint(const gp_target_model_t*) { return 0x8a5df6f667f33425ull; }

void Fill(policy_model_t* m) {
  m->utime = 1'700'000'000'000'019;
  m->kind = model_status_t::KIND_POLICY;
  m->version = 1'700'000'000'800'000;
  m->checksum = 0x2345bcde;
  m->n_state = 3;  // small: the encoding, not the model's checks, is under test
  m->n_centres = 2;
  m->n_weights = 10;
  m->state_index = {0, 3, 25};
  m->offset = RampVec(3, 0.25);
  m->scale = RampVec(3, 1.5);
  m->centres = {RampVec(3, -0.5), RampVec(3, 0.75)};
  m->sigma_s = 0.875;
  m->weights = RampVec(10, -1.0);
  m->epsilon = 0.0625;
  m->n_samples = 320002;
}
void ExpectEqual(const policy_model_t& got, const policy_model_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(kind); EXPECT_FIELD(version); EXPECT_FIELD(checksum);
  EXPECT_FIELD(n_state); EXPECT_FIELD(n_centres); EXPECT_FIELD(n_weights); EXPECT_FIELD(state_index);
  EXPECT_FIELD(offset); EXPECT_FIELD(scale); EXPECT_FIELD(centres); EXPECT_FIELD(sigma_s);
  EXPECT_FIELD(weights); EXPECT_FIELD(epsilon); EXPECT_FIELD(n_samples);
}
int EncodedSize(const policy_model_t& m) {
  const int n = m.n_state, K = m.n_centres;
  return 8 + 8 + 1 + 8 + 8 + 3 * 4 + n * 4 + 2 * n * 8 + K * n * 8 + 8 + m.n_weights * 8 + 8 + 4;
}
constexpr uint64_t Fingerprint(const policy_model_t*) { return 0x74b6842a417a5a4bull; }

void Fill(striking_model_t* m) {
  m->utime = 1'700'000'000'000'021;
  m->kind = model_status_t::KIND_STRIKING;
  m->version = 17;
  m->checksum = 0x3456cdef;
  m->capacity = 100;
  m->n_entries = 2;
  m->dim = 3;
  m->positions = {RampVec(3, -1.5), RampVec(3, 0.25)};
  m->rewards = {0.75, -0.125};
  m->sigma_h_inv2[0] = 100.0;
  m->sigma_h_inv2[1] = 50.0;
  m->sigma_h_inv2[2] = 25.0;
  m->gamma = 0.25;
}
void ExpectEqual(const striking_model_t& got, const striking_model_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(kind); EXPECT_FIELD(version); EXPECT_FIELD(checksum);
  EXPECT_FIELD(capacity); EXPECT_FIELD(n_entries); EXPECT_FIELD(dim); EXPECT_FIELD(positions);
  EXPECT_FIELD(rewards); EXPECT_ARRAY(sigma_h_inv2); EXPECT_FIELD(gamma);
}
int EncodedSize(const striking_model_t& m) { return 8 + 8 + 1 + 8 + 8 + 3 * 4 + m.n_entries * 4 * 8 + 4 * 8; }
constexpr uint64_t Fingerprint(const striking_model_t*) { return 0x8ff32206fbafb97dull; }  // the Python lcm-gen output agrees

void Fill(target_prediction_t* m) {
  m->utime = 1'700'000'000'000'018;
  m->flight_id = 23;
  m->racket_utime = 1'700'000'000'000'018;
  m->ball_utime = 1'700'000'000'000'011;
  m->time_since_swing = 0.125;
  m->valid = true;
  m->mean_x = -0.25;
  m->mean_z = 1.0625;
  m->var_x = 0.0025;
  m->var_z = 0.0016;
  m->model_version = 1'700'000'000'700'000;
  m->n_inputs = 15;
  m->inputs = RampVec(15, -1.25);
}
void ExpectEqual(const target_prediction_t& got, const target_prediction_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(flight_id); EXPECT_FIELD(racket_utime); EXPECT_FIELD(ball_utime);
  EXPECT_FIELD(time_since_swing); EXPECT_FIELD(valid); EXPECT_FIELD(mean_x); EXPECT_FIELD(mean_z);
  EXPECT_FIELD(var_x); EXPECT_FIELD(var_z); EXPECT_FIELD(model_version); EXPECT_FIELD(n_inputs);
  EXPECT_FIELD(inputs);
}
int EncodedSize(const target_prediction_t& m) {
  return 8 + 8 + 4 + 8 + 8 + 8 + 1 + 4 * 8 + 8 + 2 + m.n_inputs * 8;
}
constexpr uint64_t Fingerprint(const target_prediction_t*) { return 0xbc973aadf6b3a22eull; }

void Fill(rally_t* m) {
  m->utime = 1'700'000'000'000'015;
  m->rally_id = 5;
  m->player_index = 1;
  m->player = "B";
  m->start_utime = 1'700'000'000'050'000;
  m->opponent_strokes = 4;
  m->robot_returns = 3;
  m->ended_by = rally_t::END_OPPONENT_OUT;
  m->first_stroke_id = 17;
}
void ExpectEqual(const rally_t& got, const rally_t& want) {
  EXPECT_FIELD(utime); EXPECT_FIELD(rally_id); EXPECT_FIELD(player_index); EXPECT_FIELD(player);
  EXPECT_FIELD(start_utime); EXPECT_FIELD(opponent_strokes); EXPECT_FIELD(robot_returns);
  EXPECT_FIELD(ended_by); EXPECT_FIELD(first_stroke_id);
}
int EncodedSize(const rally_t& m) {
  return 8 + 8 + 4 + 1 + (4 + static_cast<int>(m.player.size()) + 1) + 8 + 4 + 4 + 1 + 4;
}
constexpr uint64_t Fingerprint(const rally_t*) { return 0x2a0f4477e343d7d0ull; }

// --- the typed tests ----------------------------------------------------------------------

template <typename T>
struct Catcher {
  std::vector<T> got;
  std::vector<std::string> channels;
  void On(const lcm::ReceiveBuffer*, const std::string& channel, const T* msg) {
    got.push_back(*msg);
    channels.push_back(channel);
  }
};

template <typename T>
class LcmRoundtrip : public ::testing::Test {};

// The one list of covered types: the typed tests run over it, and the coverage test below
// compares it with the structs of msgs/.
#define TTBOT_COVERED_MESSAGE_TYPES                                                        \
  ball_detections_t, ball_position_t, ball_state_t, ball_truth_t, control_command_t,       \
      decision_t, fault_t, gp_target_model_t, loop_stats_t, model_status_t, opponent_stroke_t, policy_model_t,       \
      striking_model_t,                                                                    \
      racket_pose_t, racket_tracker_model_t, rally_t, robot_command_t, robot_state_t, strike_plan_t,       \
      stroke_result_t, target_prediction_t
using MessageTypes = ::testing::Types<TTBOT_COVERED_MESSAGE_TYPES>;

struct TypeName {
  template <typename T>
  static std::string GetName(int) { return T::getTypeName(); }
};
TYPED_TEST_SUITE(LcmRoundtrip, MessageTypes, TypeName);

TYPED_TEST(LcmRoundtrip, MemqPublishReceiveDecodesEqual) {
  lcm::LCM lc("memq://");
  ASSERT_TRUE(lc.good());
  Catcher<TypeParam> catcher;
  const std::string channel = std::string("TT_TEST_") + TypeParam::getTypeName();
  lc.subscribe(channel, &Catcher<TypeParam>::On, &catcher);

  TypeParam want;
  Fill(&want);
  ASSERT_EQ(lc.publish(channel, &want), 0);
  // memq delivers on the next handle(); a zero timeout keeps a lost message from hanging.
  while (lc.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(catcher.got.size(), 1u);
  EXPECT_EQ(catcher.channels[0], channel);
  ExpectEqual(catcher.got[0], want);
}

TYPED_TEST(LcmRoundtrip, FilledDiffersFromDefault) {
  // Guards the test itself: a round trip of default values would prove nothing. lcm-gen's
  // classes have no constructor, so `{}` (value-initialisation) is what zeroes the blank.
  TypeParam filled, blank{};
  Fill(&filled);
  std::vector<uint8_t> a(filled.getEncodedSize()), b(blank.getEncodedSize());
  filled.encode(a.data(), 0, static_cast<int>(a.size()));
  blank.encode(b.data(), 0, static_cast<int>(b.size()));
  EXPECT_NE(a, b);
}

TYPED_TEST(LcmRoundtrip, EncodedSizeAndFingerprintStable) {
  TypeParam m;
  Fill(&m);
  EXPECT_EQ(m.getEncodedSize(), EncodedSize(m));
  EXPECT_EQ(static_cast<uint64_t>(TypeParam::getHash()), Fingerprint(static_cast<TypeParam*>(nullptr)))
      << std::hex << "0x" << static_cast<uint64_t>(TypeParam::getHash());

  std::vector<uint8_t> first(m.getEncodedSize()), second(m.getEncodedSize());
  ASSERT_EQ(m.encode(first.data(), 0, static_cast<int>(first.size())), static_cast<int>(first.size()));
  ASSERT_EQ(m.encode(second.data(), 0, static_cast<int>(second.size())), static_cast<int>(second.size()));
  EXPECT_EQ(first, second);
  // The first 8 bytes on the wire are the fingerprint, big-endian.
  uint64_t wire = 0;
  for (int k = 0; k < 8; ++k) wire = (wire << 8) | first[k];
  EXPECT_EQ(wire, Fingerprint(static_cast<TypeParam*>(nullptr)));
  // A buffer one byte short must be refused, not overrun.
  TypeParam back;
  EXPECT_LT(back.decode(first.data(), 0, static_cast<int>(first.size()) - 1), 0);
}

template <typename... T>
std::set<std::string> TypeNames() {
  return {T::getTypeName()...};
}

// Every struct declared in msgs/*.lcm (the folder listed now, not a list kept here) has a case.
TEST(LcmRoundtripCoverage, EveryTypeInMsgsHasARoundTripCase) {
  const std::filesystem::path dir = std::filesystem::path(TTBOT_SOURCE_DIR) / "msgs";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::set<std::string> declared;
  const std::regex strukt(R"(\bstruct\s+(\w+))");
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".lcm") continue;
    std::ifstream f(entry.path());
    std::stringstream text;
    text << f.rdbuf();
    const std::string body = std::regex_replace(text.str(), std::regex("//[^\n]*"), "");
    for (std::sregex_iterator it(body.begin(), body.end(), strukt), end; it != end; ++it) declared.insert((*it)[1]);
  }
  const std::set<std::string> covered = TypeNames<TTBOT_COVERED_MESSAGE_TYPES>();
  EXPECT_GE(declared.size(), 15u);  // guards the listing itself
  for (const auto& t : declared) EXPECT_TRUE(covered.count(t)) << t << " (msgs/) has no round-trip case here";
  for (const auto& t : covered) EXPECT_TRUE(declared.count(t)) << t << " has a case but is not declared in msgs/";
}

}  // namespace
}  // namespace ttbot::wire
