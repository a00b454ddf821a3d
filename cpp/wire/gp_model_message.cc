#include "wire/gp_model_message.h"

#include <iterator>

#include <ttbot_msgs/model_status_t.hpp>

#include "wire/model_checksum.h"
#include "wire/model_fields.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

using Msg = ttbot_msgs::gp_target_model_t;

// Offsets of the payload's leading fields in the encoding (after the common header).
constexpr std::size_t kFeatureSetAt = kModelHeaderBytes;
constexpr std::size_t kNInputsAt = kFeatureSetAt + 1;
constexpr std::size_t kNTrainAt = kNInputsAt + 4;
constexpr std::size_t kNInducingAt = kNTrainAt + 4;
constexpr std::size_t kNBlocksAt = kNInducingAt + 4;
constexpr std::size_t kSizesEnd = kNBlocksAt + 4 + 4;  // n_blocks, n_strokes

bool GoodPair(const char* name, const double (&v)[2], bool positive, std::string* reason) {
  for (std::size_t i = 0; i < 2; ++i)
    if (!GoodField(FieldAt(name, i), v[i], positive, reason)) return false;
  return true;
}

template <class Rows2>
void AddRows(const Rows2& rows, ModelChecksum* c) {
  for (const auto& row : rows) c->Doubles(row.begin(), row.end());
}

}  // namespace

namespace {
// Bytes up to and including jitter: the offset of n_var_bins.
std::size_t BytesBeforeCalibration(std::size_t d, std::size_t n, std::size_t B, std::size_t nb) {
  const std::size_t doubles = 3 * d + n * d + nb * d + B * d + 2 + 2 * n + 2 * d + 2 + 2 + 1;
  return kSizesEnd + 8 * doubles + 4 * n;
}
}  // namespace

std::size_t GpModelEncodedBytes(int n_inputs, int n_train, int n_inducing, int n_blocks, int n_var_bins) {
  const std::size_t d = n_inputs, k = n_var_bins;
  return BytesBeforeCalibration(d, n_train, n_inducing, n_blocks) + 4 + 8 * (1 + d + k + 2 * k);
}

std::size_t GpModelMaxBytes() {
  return GpModelEncodedBytes(prediction::kMaxTargetInputs, kMaxGpTrain, kMaxGpInducing, kMaxGpTrain, kMaxGpVarBins);
}

uint32_t GpModelChecksum(const Msg& m) {
  ModelChecksum c;
  c.Int8(m.feature_set);
  for (int32_t v : {m.n_inputs, m.n_train, m.n_inducing, m.n_blocks, m.n_strokes}) c.Int32(v);
  c.Doubles(m.input_mean.begin(), m.input_mean.end());
  c.Doubles(m.input_scale.begin(), m.input_scale.end());
  AddRows(m.train_u, &c);
  for (int32_t b : m.block_of) c.Int32(b);
  c.Doubles(m.block_scale.begin(), m.block_scale.end());
  AddRows(m.block_center, &c);
  AddRows(m.inducing_u, &c);
  c.Doubles(std::begin(m.target_mean), std::end(m.target_mean));
  AddRows(m.train_y, &c);
  AddRows(m.length_scale, &c);
  c.Doubles(std::begin(m.signal_var), std::end(m.signal_var));
  c.Doubles(std::begin(m.noise_var), std::end(m.noise_var));
  c.Double(m.jitter);
  c.Int32(m.n_var_bins);
  c.Double(m.phase_bias);
  c.Doubles(m.phase_weights.begin(), m.phase_weights.end());
  c.Doubles(m.var_bin_start.begin(), m.var_bin_start.end());
  AddRows(m.var_scale, &c);
  return c.value();
}

Msg GpModelMessage(const prediction::GpTargetModel& model, int64_t version, int64_t utime) {
  Msg m{};
  m.utime = utime;
  m.kind = ttbot_msgs::model_status_t::KIND_GP;
  m.version = version;
  m.feature_set = static_cast<int8_t>(model.feature_set);
  m.n_inputs = model.n_inputs();
  m.n_train = model.n_train();
  m.n_inducing = model.n_inducing();
  m.n_blocks = model.n_blocks();
  m.n_strokes = model.n_strokes;
  m.input_mean = VectorValues(model.input_mean);
  m.input_scale = VectorValues(model.input_scale);
  m.train_u = MatrixRows(model.train_u);
  m.block_of.assign(model.block_of.data(), model.block_of.data() + model.block_of.size());
  m.block_scale = VectorValues(model.block_scale);
  m.block_center = MatrixRows(model.block_center);
  m.inducing_u = MatrixRows(model.inducing_u);
  m.train_y = MatrixRows(model.train_y);
  m.length_scale = MatrixRows(model.length_scale);
  for (int a = 0; a < 2; ++a) {
    m.target_mean[a] = model.target_mean[a];
    m.signal_var[a] = model.signal_var[a];
    m.noise_var[a] = model.noise_var[a];
  }
  m.jitter = model.jitter;
  m.n_var_bins = model.n_var_bins();
  m.phase_bias = model.n_var_bins() > 0 ? model.phase_bias : 0.0;
  m.phase_weights = model.n_var_bins() > 0 ? VectorValues(model.phase_weights) : std::vector<double>(m.n_inputs, 0.0);
  m.var_bin_start = VectorValues(model.var_bin_start);
  m.var_scale.assign(2, std::vector<double>(m.n_var_bins));
  for (int a = 0; a < 2; ++a)
    for (int i = 0; i < m.n_var_bins; ++i) m.var_scale[a][i] = model.var_scale(a, i);
  m.checksum = GpModelChecksum(m);
  return m;
}

std::vector<uint8_t> EncodeGpModel(const Msg& msg) { return EncodeMessage(msg); }

bool DecodeGpModel(const uint8_t* data, std::size_t size, prediction::GpTargetModel* model, std::string* reason) {
  // 1. The header and the declared sizes, from the raw bytes.
  if (!GoodModelHeader(data, size, kSizesEnd, static_cast<uint64_t>(Msg::getHash()), "gp_target_model_t",
                       ttbot_msgs::model_status_t::KIND_GP, "KIND_GP", reason))
    return false;
  const int8_t feature_set = static_cast<int8_t>(data[kFeatureSetAt]);
  const int32_t d = PeekInt32(data, kNInputsAt), n = PeekInt32(data, kNTrainAt);
  const int32_t B = PeekInt32(data, kNInducingAt), nb = PeekInt32(data, kNBlocksAt);
  static_assert(Msg::FEATURES_STROKE == prediction::kFeaturesStroke &&
                Msg::FEATURES_STROKE_SWING == prediction::kFeaturesStrokeSwing);
  if (prediction::FeatureSetInputs(feature_set) == 0) {
    *reason = "feature_set " + std::to_string(feature_set) + " is neither FEATURES_STROKE (" +
              std::to_string(Msg::FEATURES_STROKE) + ") nor FEATURES_STROKE_SWING (" +
              std::to_string(Msg::FEATURES_STROKE_SWING) + ")";
    return false;
  }
  if (d != prediction::FeatureSetInputs(feature_set)) {
    *reason = "n_inputs " + std::to_string(d) + ": " +
              (feature_set == Msg::FEATURES_STROKE ? "FEATURES_STROKE" : "FEATURES_STROKE_SWING") + " has " +
              std::to_string(prediction::FeatureSetInputs(feature_set)) + " inputs";
    return false;
  }
  if (n < 1 || n > kMaxGpTrain) {
    *reason = "n_train " + std::to_string(n) + " is out of range [1, " + std::to_string(kMaxGpTrain) + "]";
    return false;
  }
  if (B < 1 || B > kMaxGpInducing) {
    *reason = "n_inducing " + std::to_string(B) + " is out of range [1, " + std::to_string(kMaxGpInducing) + "]";
    return false;
  }
  if (nb < 1 || nb > n) {
    *reason = "n_blocks " + std::to_string(nb) + " is out of range [1, n_train = " + std::to_string(n) + "]";
    return false;
  }
  // The calibration's size follows the arrays these sizes fix.
  const std::size_t var_bins_at = BytesBeforeCalibration(d, n, B, nb);
  if (size < var_bins_at + 4) {
    *reason = "truncated: " + std::to_string(size) + " bytes, a gp_target_model_t of n_train " + std::to_string(n) +
              ", n_inducing " + std::to_string(B) + ", n_blocks " + std::to_string(nb) + " has at least " +
              std::to_string(GpModelEncodedBytes(d, n, B, nb, 0));
    return false;
  }
  const int32_t k = PeekInt32(data, var_bins_at);
  if (k < 0 || k > kMaxGpVarBins) {
    *reason = "n_var_bins " + std::to_string(k) + " is out of range [0, " + std::to_string(kMaxGpVarBins) + "]";
    return false;
  }
  // 2. LCM's decode, of exactly the bytes these sizes take (so nothing is allocated for more).
  const std::size_t expected = GpModelEncodedBytes(d, n, B, nb, k);
  if (size != expected) {
    *reason = std::string(size < expected ? "truncated" : "malformed") + ": " + std::to_string(size) +
              " bytes, a gp_target_model_t of n_train " + std::to_string(n) + ", n_inducing " + std::to_string(B) +
              ", n_blocks " + std::to_string(nb) + " has " + std::to_string(expected);
    return false;
  }
  Msg msg;
  if (!DecodeExactly(data, size, &msg, reason)) return false;
  // 3. The checksum.
  const uint32_t crc = GpModelChecksum(msg);
  if (msg.checksum != static_cast<int64_t>(crc)) {
    *reason = "checksum " + std::to_string(msg.checksum) + " != payload's " + std::to_string(crc);
    return false;
  }
  // 4. The fields, in message order.
  if (msg.n_strokes < 0) {
    *reason = "n_strokes " + std::to_string(msg.n_strokes) + " is negative";
    return false;
  }
  if (!GoodFields("input_mean", msg.input_mean, false, reason) ||
      !GoodFields("input_scale", msg.input_scale, true, reason) ||
      !GoodFieldRows("train_u", msg.train_u, false, reason))
    return false;
  std::vector<int> count(nb, 0);
  for (int i = 0; i < n; ++i) {
    const int32_t b = msg.block_of[i];
    if (b < 0 || b >= nb) {
      *reason = FieldAt("block_of", i) + " is " + std::to_string(b) + ", not a block of 0.." + std::to_string(nb - 1);
      return false;
    }
    ++count[b];
  }
  for (int b = 0; b < nb; ++b) {
    if (count[b] == 0) {
      *reason = "block " + std::to_string(b) + " is empty: no block_of entry names it";
      return false;
    }
    if (count[b] > kMaxGpBlock) {
      *reason = "block " + std::to_string(b) + " has " + std::to_string(count[b]) + " samples, more than " +
                std::to_string(kMaxGpBlock);
      return false;
    }
  }
  if (!GoodFields("block_scale", msg.block_scale, true, reason) ||
      !GoodFieldRows("block_center", msg.block_center, false, reason) ||
      !GoodFieldRows("inducing_u", msg.inducing_u, false, reason) ||
      !GoodPair("target_mean", msg.target_mean, false, reason) ||
      !GoodFieldRows("train_y", msg.train_y, false, reason) ||
      !GoodFieldRows("length_scale", msg.length_scale, true, reason) ||
      !GoodPair("signal_var", msg.signal_var, true, reason) || !GoodPair("noise_var", msg.noise_var, true, reason) ||
      !GoodField("jitter", msg.jitter, false, reason))
    return false;
  if (msg.jitter < 0) {
    *reason = "jitter is " + FieldNumber(msg.jitter) + ", must be >= 0";
    return false;
  }
  if (!GoodField("phase_bias", msg.phase_bias, false, reason) ||
      !GoodFields("phase_weights", msg.phase_weights, false, reason) ||
      !GoodFields("var_bin_start", msg.var_bin_start, false, reason) ||
      !GoodFieldRows("var_scale", msg.var_scale, true, reason))
    return false;
  for (int i = 1; i < k; ++i)
    if (!(msg.var_bin_start[i] > msg.var_bin_start[i - 1])) {
      *reason = FieldAt("var_bin_start", i) + " is " + FieldNumber(msg.var_bin_start[i]) +
                ", not above the one before: the starts must increase strictly";
      return false;
    }
  prediction::GpTargetModel m;
  m.version = msg.version;
  m.feature_set = msg.feature_set;
  m.n_strokes = msg.n_strokes;
  m.input_mean = Eigen::Map<const Eigen::VectorXd>(msg.input_mean.data(), d);
  m.input_scale = Eigen::Map<const Eigen::VectorXd>(msg.input_scale.data(), d);
  RowsToMatrix(msg.train_u, &m.train_u);
  m.block_of = Eigen::Map<const Eigen::VectorXi>(msg.block_of.data(), n);
  m.block_scale = Eigen::Map<const Eigen::VectorXd>(msg.block_scale.data(), d);
  RowsToMatrix(msg.block_center, &m.block_center);
  RowsToMatrix(msg.inducing_u, &m.inducing_u);
  RowsToMatrix(msg.train_y, &m.train_y);
  RowsToMatrix(msg.length_scale, &m.length_scale);
  for (int a = 0; a < 2; ++a) {
    m.target_mean[a] = msg.target_mean[a];
    m.signal_var[a] = msg.signal_var[a];
    m.noise_var[a] = msg.noise_var[a];
  }
  m.jitter = msg.jitter;
  if (k > 0) {
    m.phase_bias = msg.phase_bias;
    m.phase_weights = Eigen::Map<const Eigen::VectorXd>(msg.phase_weights.data(), d);
    m.var_bin_start = Eigen::Map<const Eigen::VectorXd>(msg.var_bin_start.data(), k);
    RowsToMatrix(msg.var_scale, &m.var_scale);
  }
  *model = std::move(m);
  return true;
}

bool LoadGpModelFile(const std::string& path, prediction::GpTargetModel* model, std::string* reason) {
  return LoadModelFile(path, GpModelMaxBytes(), "GP model", DecodeGpModel, model, reason);
}

}  // namespace ttbot::wire
