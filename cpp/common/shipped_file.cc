#include "common/shipped_file.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <cstring>
#include <stdexcept>

namespace ttbot::common {
namespace {

// The folder of a file, resolved to an absolute path without symlinks; "" if it cannot be.
std::string RealDir(const char* path) {
  char buf[PATH_MAX];
  if (!path || !realpath(path, buf)) return "";
  std::string p(buf);
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}

bool IsFile(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

std::vector<std::string> ShippedFileCandidates(const std::string& name) {
  std::string code_dir;
  Dl_info info{};
  // dladdr names the main executable by its argv[0] (maybe a bare name found on PATH): only a
  // name with a folder is taken; /proc/self/exe covers the executable anyway.
  if (dladdr(reinterpret_cast<void*>(&ShippedFileCandidates), &info) && info.dli_fname &&
      std::strchr(info.dli_fname, '/'))
    code_dir = RealDir(info.dli_fname);
  const std::string exe_dir = RealDir("/proc/self/exe");
  std::vector<std::string> out;
  auto add = [&](const std::string& dir, const char* sub) {
    if (dir.empty()) return;
    const std::string c = dir + sub + name;
    for (const auto& o : out)
      if (o == c) return;
    out.push_back(c);
  };
  add(code_dir, "/config/");
  add(code_dir, "/../share/ttbot/");
  add(exe_dir, "/../share/ttbot/");
  add(exe_dir, "/config/");
  return out;
}

std::string ShippedFilePath(const std::string& name) {
  const std::vector<std::string> c = ShippedFileCandidates(name);
  for (const auto& p : c)
    if (IsFile(p)) return p;
  std::string looked;
  for (const auto& p : c) looked += "\n  " + p;
  throw std::runtime_error("shipped file " + name + " not found; looked in:" + looked);
}

}  // namespace ttbot::common
