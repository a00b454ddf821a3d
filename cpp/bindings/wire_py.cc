// Bindings of ttbot::wire: the channel list of cpp/wire/channels.h, so Python never keeps a
// second copy of channel names or their message types.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "bindings/py_archive.h"
#include "wire/channels.h"
#include "wire/gp_model_message.h"
#include "wire/model_checksum.h"
#include "wire/policy_model_message.h"
#include "wire/racket_tracker_model_message.h"
#include "wire/striking_model_message.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

// The C++ checksum of an encoded message of type Msg (its checksum field not read).
template <class Msg, uint32_t (*Checksum)(const Msg&)>
uint32_t MessageChecksum(const py::bytes& data) {
  const std::string b = data;
  Msg msg;
  const int used = msg.decode(b.data(), 0, static_cast<int>(b.size()));
  if (used < 0 || static_cast<std::size_t>(used) != b.size())
    throw py::value_error(std::string("not one encoded ") + Msg::getTypeName());
  return Checksum(msg);
}

}  // namespace

void InitWire(py::module_& m) {
  // A plain dict (not a bound struct) so callers can iterate, pickle and print it freely;
  // the type name is the LCM struct in package ttbot_msgs (Python: ttbot.msgs.<type>).
  py::dict channels;
  for (const wire::ChannelInfo& c : wire::kChannels) {
    channels[py::str(c.name)] = py::make_tuple(py::str(c.type), py::str(c.what));
  }
  m.attr("CHANNELS") = channels;

  // The C++ side of the model messages, so tests can hold Python's
  // encoding (ttbot.models) against it.
  m.def("racket_tracker_model_message",
        [](const py::object& model, int64_t version, int64_t utime) {
          const auto msg = wire::RacketTrackerModelMessage(
              ConfigFromPy<perception::RacketTrackerModel>(model, "model"), version, utime);
          std::string bytes(msg.getEncodedSize(), '\0');
          msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
          return py::bytes(bytes);
        },
        py::arg("model"), py::arg("version"), py::arg("utime") = 0,
        "The encoded racket_tracker_model_t of a model dict (racket_tracker_model.h's fields), its\n"
        "checksum computed by C++ (wire/model_checksum.h)");
  m.def("decode_racket_tracker_model",
        [](const py::bytes& data) {
          const std::string b = data;
          perception::RacketTrackerModel model;
          std::string reason;
          if (!wire::DecodeRacketTrackerModel(reinterpret_cast<const uint8_t*>(b.data()), b.size(), &model, &reason))
            throw py::value_error(reason);
          return ToPyDict(model);
        },
        py::arg("data"),
        "Decodes and validates an encoded racket_tracker_model_t as ttbot-rt does (declared sizes,\n"
        "checksum, finite numbers, ranges); ValueError with ttbot-rt's refusal reason");
  m.def("gp_model_checksum", &MessageChecksum<ttbot_msgs::gp_target_model_t, &wire::GpModelChecksum>, py::arg("data"),
        "CRC-32 of an encoded gp_target_model_t's canonical payload, computed by C++ (the message's\n"
        "checksum field is not read); for holding ttbot.models' own computation against it");
  m.def("policy_model_checksum", &MessageChecksum<ttbot_msgs::policy_model_t, &wire::PolicyModelChecksum>,
        py::arg("data"), "The same for an encoded policy_model_t");
  m.def("striking_model_checksum", &MessageChecksum<ttbot_msgs::striking_model_t, &wire::StrikingModelChecksum>,
        py::arg("data"), "The same for an encoded striking_model_t");
  m.def("decode_striking_model",
        [](const py::bytes& data) {
          const std::string b = data;
          wire::StrikingModel model;
          std::string reason;
          if (!wire::DecodeStrikingModel(reinterpret_cast<const uint8_t*>(b.data()), b.size(), &model, &reason))
            throw py::value_error(reason);
          Eigen::MatrixXd P(model.entries.size(), 3);
          Eigen::VectorXd R(model.entries.size());
          for (std::size_t i = 0; i < model.entries.size(); ++i) P.row(i) = model.entries[i].pos, R[i] = model.entries[i].reward;
          py::dict d;
          d["version"] = model.version;
          d["capacity"] = model.config.capacity;
          d["sigma_h_inv2"] = Eigen::Vector3d(model.config.sigma_h_inv2);
          d["gamma"] = model.config.gamma;
          d["positions"] = P;
          d["rewards"] = R;
          return d;
        },
        py::arg("data"),
        "Decodes and validates an encoded striking_model_t as ttbot-rt does (sizes, U_N, dim, checksum,\n"
        "finite numbers); dict of version, capacity, sigma_h_inv2, gamma, positions, rewards; ValueError with\n"
        "ttbot-rt's refusal reason");
  m.def("gp_model_max_bytes", &wire::GpModelMaxBytes, "Largest valid gp_target_model_t encoding [bytes]");
  m.def("crc32", [](const py::bytes& data) {
          const std::string b = data;
          return wire::Crc32(b.data(), b.size());
        }, py::arg("data"), "CRC-32 of the model checksum (wire/model_checksum.h)");
}
}  // namespace ttbot::bindings
