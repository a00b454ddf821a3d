#include "wire/model_fields.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "wire/model_header.h"

namespace ttbot::wire {

std::string FieldNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string FieldAt(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }
std::string FieldAt(const char* name, std::size_t i, std::size_t j) {
  return FieldAt(name, i) + "[" + std::to_string(j) + "]";
}

bool GoodField(const std::string& name, double v, bool positive, std::string* reason) {
  if (!std::isfinite(v)) {
    *reason = name + " is " + FieldNumber(v);
    return false;
  }
  if (positive && !(v > 0)) {
    *reason = name + " is " + FieldNumber(v) + ", must be > 0";
    return false;
  }
  return true;
}

bool GoodFields(const char* name, const std::vector<double>& v, bool positive, std::string* reason) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!GoodField(FieldAt(name, i), v[i], positive, reason)) return false;
  return true;
}

bool GoodFieldRows(const char* name, const std::vector<std::vector<double>>& m, bool positive, std::string* reason) {
  for (std::size_t i = 0; i < m.size(); ++i)
    for (std::size_t j = 0; j < m[i].size(); ++j)
      if (!GoodField(FieldAt(name, i, j), m[i][j], positive, reason)) return false;
  return true;
}

bool GoodModelHeader(const uint8_t* data, std::size_t size, std::size_t min_size, uint64_t fingerprint,
                     const char* type_name, int8_t kind, const char* kind_name, std::string* reason) {
  if (size < min_size) {
    *reason = "truncated: " + std::to_string(size) + " bytes, shorter than the header and sizes (" +
              std::to_string(min_size) + ")";
    return false;
  }
  ModelHeader h;
  PeekModelHeader(data, size, &h);
  if (h.fingerprint != fingerprint) {
    char text[128];
    std::snprintf(text, sizeof text, "not a %s (type fingerprint 0x%016llx)", type_name,
                  static_cast<unsigned long long>(h.fingerprint));
    *reason = text;
    return false;
  }
  if (h.kind != kind) {
    *reason = "kind " + std::to_string(h.kind) + " is not " + kind_name + " (" + std::to_string(kind) + ")";
    return false;
  }
  return true;
}

void RowsToMatrix(const std::vector<std::vector<double>>& rows, Eigen::MatrixXd* out) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size()), d = n ? static_cast<Eigen::Index>(rows[0].size()) : 0;
  out->resize(n, d);
  for (Eigen::Index i = 0; i < n; ++i) out->row(i) = Eigen::Map<const Eigen::RowVectorXd>(rows[i].data(), d);
}

std::vector<std::vector<double>> MatrixRows(const Eigen::MatrixXd& m) {
  std::vector<std::vector<double>> out(m.rows(), std::vector<double>(m.cols()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out[i][j] = m(i, j);
  return out;
}

std::vector<double> VectorValues(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

bool ReadModelFile(const std::string& path, std::size_t max_bytes, const char* what, std::vector<uint8_t>* bytes,
                   std::string* reason) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    *reason = path + ": cannot be read";
    return false;
  }
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<std::size_t>(size) > max_bytes) {
    *reason = path + ": " + std::to_string(size) + " bytes, more than the largest " + what + " (" +
              std::to_string(max_bytes) + ")";
    return false;
  }
  bytes->resize(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes->data()), size)) {
    *reason = path + ": cannot be read";
    return false;
  }
  return true;
}

}  // namespace ttbot::wire
