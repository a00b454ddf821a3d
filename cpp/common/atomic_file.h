#pragma once

// Every file ttbot's C++ code writes (the run summary, a benchmark's JSON, a racket tracker
// model, a camera calibration) goes through WriteFileAtomically, the C++ side of
// python/ttbot/atomic_io.py: the bytes go to a temporary file beside `path`,
//
//     .<name>.<pid>.ttbot-tmp   -> write, fsync -> rename over <name> -> fsync the folder
//
// so a reader, a crash or a SIGKILL sees the old file or the new one, never half of one. The
// temporary name is hidden and ends in a suffix no result has; the Python jobs remove the ones
// a killed writer left (atomic_io.clean_temps).

#include <string>

namespace ttbot::common {

// The temporary file's name beside `path` for process `pid`.
std::string AtomicTempPath(const std::string& path, long pid);

// Writes `contents` to `path` as described above. Throws std::runtime_error naming the path
// and the system's reason when any step fails; the temporary file is removed then.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace ttbot::common
