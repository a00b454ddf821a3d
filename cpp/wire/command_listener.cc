#include "wire/command_listener.h"

#include <string>

#include <ttbot_msgs/control_command_t.hpp>

#include "wire/channels.h"

namespace ttbot::wire {
namespace {

std::string CommandName(int8_t c) {
  using C = ttbot_msgs::control_command_t;
  switch (c) {
    case C::START: return "START";
    case C::STOP: return "STOP";
    case C::SERVE: return "SERVE";
    case C::SHUTDOWN: return "SHUTDOWN";
    case C::RESET: return "RESET";
  }
  return "command " + std::to_string(c);
}

}  // namespace

CommandListener::CommandListener(lcm_t* lcm, const AuthPolicy& auth)
    : lcm_(lcm), stats_(kControl), auth_(auth), verifier_(kControl, auth) {
  subscription_ = lcm_subscribe(lcm_, kControl, &CommandListener::OnMessage, this);
  thread_ = std::thread([this] { Loop(); });
}

CommandListener::~CommandListener() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  lcm_unsubscribe(lcm_, subscription_);
}

void CommandListener::Loop() {
  while (!stop_.load()) {
    lcm_handle_timeout(lcm_, 50);
    stats_.ReportSuppressed();
  }
}

void CommandListener::OnMessage(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* self = static_cast<CommandListener*>(user);
  self->stats_.Received();
  std::size_t size = 0;
  const AuthVerdict auth = self->verifier_.Check(static_cast<const uint8_t*>(rbuf->data), rbuf->data_size, &size);
  ttbot_msgs::control_command_t cmd;
  if (cmd.decode(rbuf->data, 0, static_cast<int>(size)) < 0) {
    self->stats_.Refused("undecodable (" + std::to_string(rbuf->data_size) + " bytes, not a control_command_t)");
    return;
  }
  const bool must_sign = self->auth_.sign_all_commands ||
                         (self->auth_.sign_shutdown_reset && (cmd.command == ttbot_msgs::control_command_t::SHUTDOWN ||
                                                              cmd.command == ttbot_msgs::control_command_t::RESET));
  if (AuthRefuses(auth, must_sign)) {
    self->stats_.Refused(CommandName(cmd.command) + ": " + AuthVerdictText(auth));
    return;
  }
  self->received_.fetch_add(1);
  switch (cmd.command) {
    case ttbot_msgs::control_command_t::START: self->running_.store(true); break;
    case ttbot_msgs::control_command_t::STOP: self->running_.store(false); break;
    case ttbot_msgs::control_command_t::SERVE: self->serves_.fetch_add(1); break;
    case ttbot_msgs::control_command_t::SHUTDOWN: self->shutdown_.store(true); break;
    case ttbot_msgs::control_command_t::RESET: self->resets_.fetch_add(1); break;
    default: self->stats_.Refused("unknown command " + std::to_string(cmd.command));
  }
}

}  // namespace ttbot::wire
