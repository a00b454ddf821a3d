#pragma once
// What every model message's decoder checks the same way (gp_model_message.h,
// policy_model_message.h): the type and kind in the header, finite (or positive) numbers with the
// refusal naming the element, and a model file read whole within the kind's size bound.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ttbot::wire {

/// "nan", "inf", "-inf" or the number with 17 significant digits.
std::string FieldNumber(double v);
/// "name[i]" and "name[i][j]".
std::string FieldAt(const char* name, std::size_t i);
std::string FieldAt(const char* name, std::size_t i, std::size_t j);

/// Finite, and > 0 when `positive`: false with *reason naming `name` and the value.
bool GoodField(const std::string& name, double v, bool positive, std::string* reason);
/// The same for every element of an array (the first bad one is the reason).
bool GoodFields(const char* name, const std::vector<double>& v, bool positive, std::string* reason);
bool GoodFieldRows(const char* name, const std::vector<std::vector<double>>& m, bool positive, std::string* reason);

/// The encoded message's header names type `fingerprint` (LCM's hash of `type_name`) and kind
/// `kind` (model_status_t::KIND_* `kind_name`); `min_size`: bytes up to the payload's sizes.
bool GoodModelHeader(const uint8_t* data, std::size_t size, std::size_t min_size, uint64_t fingerprint,
                     const char* type_name, int8_t kind, const char* kind_name, std::string* reason);

/// Rows of a message's 2-D array as a matrix, and back; a vector as a message's array.
void RowsToMatrix(const std::vector<std::vector<double>>& rows, Eigen::MatrixXd* out);
std::vector<std::vector<double>> MatrixRows(const Eigen::MatrixXd& m);
std::vector<double> VectorValues(const Eigen::VectorXd& v);

/// A message's LCM encoding (what a model file holds).
template <class Msg>
std::vector<uint8_t> EncodeMessage(const Msg& msg) {
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

/// LCM's decode, which must consume exactly `size` bytes: false with the reason otherwise.
template <class Msg>
bool DecodeExactly(const uint8_t* data, std::size_t size, Msg* msg, std::string* reason) {
  const int used = msg->decode(data, 0, static_cast<int>(size));
  if (used >= 0 && static_cast<std::size_t>(used) == size) return true;
  *reason = "undecodable: " + std::to_string(size) + " bytes do not hold one " + Msg::getTypeName();
  return false;
}

/// Reads a model file of at most `max_bytes` (`what` names the model in the reason, e.g. "GP
/// model"). False with the reason, which starts with the path.
bool ReadModelFile(const std::string& path, std::size_t max_bytes, const char* what, std::vector<uint8_t>* bytes,
                   std::string* reason);

/// ReadModelFile, then `decode(data, size, model, reason)` (a Decode*Model function); a decoding
/// reason is prefixed with the path.
template <class Model, class Decode>
bool LoadModelFile(const std::string& path, std::size_t max_bytes, const char* what, Decode decode, Model* model,
                   std::string* reason) {
  std::vector<uint8_t> bytes;
  if (!ReadModelFile(path, max_bytes, what, &bytes, reason)) return false;
  if (decode(bytes.data(), bytes.size(), model, reason)) return true;
  *reason = path + ": " + *reason;
  return false;
}

}  // namespace ttbot::wire
