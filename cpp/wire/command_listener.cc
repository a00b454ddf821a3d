#include "wire/command_listener.h"

#include <string>

#include <ttbot_msgs/control_command_t.hpp>

#include "wire/channels.h"

namespace ttbot::wire {

CommandListener::CommandListener(lcm_t* lcm) : lcm_(lcm), stats_(kControl) {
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
  ttbot_msgs::control_command_t cmd;
  if (cmd.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) {
    self->stats_.Refused("undecodable (" + std::to_string(rbuf->data_size) + " bytes, not a control_command_t)");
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
