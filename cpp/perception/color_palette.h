#pragma once
// HSV colour quantisation of the racket tracker (Wang et al., IROS 2011, §III-A: "the HSV
// colour space quantised into 100 bins by k-means over sample frames"). The K centres are learnt
// by the Python job (python/ttbot/perception/train_racket.py); here a pixel is mapped to its
// nearest centre.
//
// Distance: k-means in raw (h, s, v) would split reds at the hue wrap (0° = 360°) and give the
// unstable hue of grey and dark pixels full weight, so both the job and this class measure
// distances in the HSV cone  e(h, s, v) = (s v cos h, s v sin h, v)  (s, v in [0, 1]), where
// hue matters in proportion to chroma s·v. Centres are stored as (h [deg], s, v).
//
// Speed: a pixel's bin is one lookup in a table over BGR quantised to kBits bits per channel
// (32³ entries, built once at construction from each cell's centre colour; 32 KiB, stays in L1).
// The table's quantisation (8 levels per channel) is far below the sensor noise of the images.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace ttbot::perception {

class ColorPalette {
 public:
  static constexpr int kBits = 5;
  static constexpr int kCells = 1 << (3 * kBits);

  /// centres_hsv: K ≥ 1 centres (h [deg, any value, taken mod 360], s, v in [0, 1]), K ≤ 255.
  /// Throws std::invalid_argument naming the bad centre.
  explicit ColorPalette(const std::vector<std::array<double, 3>>& centres_hsv);

  int size() const { return static_cast<int>(centres_.size()); }

  /// Index into the lookup table of an 8-bit BGR pixel.
  static int ColourIndex(uint8_t b, uint8_t g, uint8_t r) {
    return ((b >> (8 - kBits)) << (2 * kBits)) | ((g >> (8 - kBits)) << kBits) | (r >> (8 - kBits));
  }
  /// Bin of a colour index (ColourIndex) / of a BGR pixel.
  int BinOfIndex(int colour_index) const { return lut_[colour_index]; }
  int Bin(uint8_t b, uint8_t g, uint8_t r) const { return lut_[ColourIndex(b, g, r)]; }
  /// Exact nearest centre of a BGR colour (no table), for checks.
  int NearestBin(uint8_t b, uint8_t g, uint8_t r) const;

  /// OpenCV's BGR → HSV (h [deg] in [0, 360), s, v in [0, 1]).
  static Eigen::Vector3d BgrToHsv(double b, double g, double r);
  /// The cone embedding e(h, s, v) of the header comment.
  static Eigen::Vector3d Embed(const Eigen::Vector3d& hsv);
  static Eigen::Vector3d EmbedBgr(uint8_t b, uint8_t g, uint8_t r) { return Embed(BgrToHsv(b, g, r)); }

  const std::vector<Eigen::Vector3d>& embedded_centres() const { return centres_; }
  const std::vector<uint8_t>& table() const { return lut_; }

 private:
  std::vector<Eigen::Vector3d> centres_;  // embedded
  std::vector<uint8_t> lut_;              // kCells
};

}  // namespace ttbot::perception
