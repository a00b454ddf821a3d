#pragma once
// Where the data files ttbot ships (config/racket_tracker.yaml, the CRF tracker's trained model)
// are found at run time: from where the running code itself lives, never from the path of the
// source tree it was built from. For a file `name`, in this order:
//
//   <code>/config/<name>           <code>: the folder of the binary or shared object holding this
//                                  library — the Python package for ttbot._core (the wheel
//                                  installs ttbot/config/<name>; a build tree has <build>/py/ttbot/config/)
//   <code>/../share/ttbot/<name>   ttbot-rt, ttbot-bench in <prefix>/bin and the files in
//   <exe>/../share/ttbot/<name>    <prefix>/share/ttbot (the wheel's data folder, `cmake --install`,
//                                  and <build>/share/ttbot next to <build>/cpp in a build tree)
//   <exe>/config/<name>            <exe>: the folder of the running executable (/proc/self/exe)
//
// The CMake build copies the shipped files to those places of the build tree and installs them
// to those of an installation (cpp/CMakeLists.txt).

#include <string>
#include <vector>

namespace ttbot::common {

/// The places ShippedFilePath looks, in order.
std::vector<std::string> ShippedFileCandidates(const std::string& name);

/// The first candidate that exists; std::runtime_error listing every candidate otherwise.
std::string ShippedFilePath(const std::string& name);

}  // namespace ttbot::common
