// The Python extension ttbot._core: one bindings file per C++ package, each adding its part.
#include <pybind11/pybind11.h>

namespace ttbot::bindings {
void InitCommon(pybind11::module_& m);
void InitWire(pybind11::module_& m);
void InitBall(pybind11::module_& m);
void InitWam(pybind11::module_& m);
void InitWorld(pybind11::module_& m);
void InitRt(pybind11::module_& m);
void InitPerception(pybind11::module_& m);
void InitPrediction(pybind11::module_& m);
void InitDecision(pybind11::module_& m);
void InitIk(pybind11::module_& m);
void InitHitting(pybind11::module_& m);
void InitTrajectory(pybind11::module_& m);
void InitStriking(pybind11::module_& m);
void InitCameraReplay(pybind11::module_& m);
}  // namespace ttbot::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "ttbot C++ core: world, kinematics, control and the realtime executive";
  m.attr("__version__") = TTBOT_VERSION;
  ttbot::bindings::InitCommon(m);
  ttbot::bindings::InitWire(m);
  ttbot::bindings::InitBall(m);
  ttbot::bindings::InitWam(m);
  ttbot::bindings::InitWorld(m);
  ttbot::bindings::InitRt(m);
  ttbot::bindings::InitPerception(m);
  ttbot::bindings::InitPrediction(m);
  ttbot::bindings::InitDecision(m);
  ttbot::bindings::InitIk(m);
  ttbot::bindings::InitHitting(m);
  ttbot::bindings::InitTrajectory(m);
  ttbot::bindings::InitStriking(m);
  ttbot::bindings::InitCameraReplay(m);
}
