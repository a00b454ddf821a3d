// Bindings of ttbot::wire: the channel list of cpp/wire/channels.h, so Python never keeps a
// second copy of channel names or their message types.
#include <pybind11/pybind11.h>

#include "wire/channels.h"

namespace py = pybind11;

namespace ttbot::bindings {
void InitWire(py::module_& m) {
  // A plain dict (not a bound struct) so callers can iterate, pickle and print it freely;
  // the type name is the LCM struct in package ttbot_msgs (Python: ttbot.msgs.<type>).
  py::dict channels;
  for (const wire::ChannelInfo& c : wire::kChannels) {
    channels[py::str(c.name)] = py::make_tuple(py::str(c.type), py::str(c.what));
  }
  m.attr("CHANNELS") = channels;
}
}  // namespace ttbot::bindings
