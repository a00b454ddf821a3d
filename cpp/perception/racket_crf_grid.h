#pragma once
// The configuration grid of the racket CRF (Wang et al., IROS 2011, §III-A) and the two fast
// operations the filter and its training share (perception/racket_crf_tracker.h,
// perception/racket_crf_learning.h):
//
//  * the unary term α·f(I, θ) for every θ at once: f is the window's normalised histogram, so
//      α·f(I, θ) = (1/A) Σ_{p ∈ window(θ)} α[bin(p)],
//    a box filter of the weight image α[bin(p)]. The image is summed once into step × step
//    cells, and every window (a whole number of cells) is read from the cells' integral image.
//  * the pairwise sum Σ_d ψ(d) P(θ − d) with ψ(d) = exp(β·g(d)) = exp(β_x d_x²) exp(β_y d_y²) over
//    |d_x|, |d_y| ≤ D: a separable 2-D convolution (two 1-D passes of 2D + 1 taps), with zero
//    outside the grid (configurations outside the image do not exist).
//
// Configuration (i, j) is the window with its top-left corner at pixel (i·step, j·step); grid
// arrays are row-major ny × nx. Everything here is allocation-free on caller-given buffers.

#include <stdexcept>

namespace ttbot::perception {

struct CrfGrid {
  int step = 4;          ///< [pixel]
  int window_cells = 8;  ///< window side in cells
  int cells_x = 0, cells_y = 0;  ///< whole cells in the image (a remainder row/column is not used)
  int nx = 0, ny = 0;            ///< configurations per row / column

  /// Throws std::invalid_argument if the window does not fit in the image.
  static CrfGrid For(int width, int height, int step, int window_cells);
  int size() const { return nx * ny; }
  int cells() const { return cells_x * cells_y; }
  double window_area_px() const { return double(window_cells * step) * double(window_cells * step); }
};

/// out (ny × nx) = window sums of cell_sums (cells_y × cells_x) divided by the window's area in
/// pixels. integral: (cells_y + 1) × (cells_x + 1) scratch.
void WindowMeans(const CrfGrid& grid, const double* cell_sums, double* integral, double* out);

/// cells (cells_y × cells_x) = Σ over configurations θ whose window covers the cell of weight(θ)
/// (the adjoint of WindowMeans without the 1/A). integral: (ny + 1) × (nx + 1) scratch.
void BackProjectWindows(const CrfGrid& grid, const double* weight, double* integral, double* cells);

/// out(x, y) = Σ_{|dx|,|dy| ≤ D} kx[dx + D] ky[dy + D] in(x − dx, y − dy), zero outside nx × ny.
/// tmp: nx × ny scratch. in and out may not alias.
void SeparableConvolve(const double* in, int nx, int ny, const double* kx, const double* ky, int D, double* tmp,
                       double* out);

}  // namespace ttbot::perception
