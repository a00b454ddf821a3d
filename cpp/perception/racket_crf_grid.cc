#include "perception/racket_crf_grid.h"

#include <algorithm>
#include <string>

namespace ttbot::perception {

CrfGrid CrfGrid::For(int width, int height, int step, int window_cells) {
  if (step < 1) throw std::invalid_argument("step_px: must be at least 1");
  if (window_cells < 1) throw std::invalid_argument("window_px: must be at least one step");
  CrfGrid g;
  g.step = step;
  g.window_cells = window_cells;
  g.cells_x = width / step;
  g.cells_y = height / step;
  g.nx = g.cells_x - window_cells + 1;
  g.ny = g.cells_y - window_cells + 1;
  if (g.nx < 1 || g.ny < 1)
    throw std::invalid_argument("window_px: a " + std::to_string(window_cells * step) + " px window does not fit a " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
  return g;
}

namespace {

// Summed-area table of a rows × cols array into (rows + 1) × (cols + 1), first row and column 0.
void IntegralImage(const double* values, int rows, int cols, double* integral) {
  const int W = cols + 1;
  std::fill(integral, integral + W, 0.0);
  for (int y = 0; y < rows; ++y) {
    double row = 0.0;
    double* I = integral + (y + 1) * W;
    const double* above = integral + y * W;
    const double* v = values + y * cols;
    I[0] = 0.0;
    for (int x = 0; x < cols; ++x) {
      row += v[x];
      I[x + 1] = above[x + 1] + row;
    }
  }
}

}  // namespace

void WindowMeans(const CrfGrid& g, const double* cell_sums, double* integral, double* out) {
  const int W = g.cells_x + 1;
  IntegralImage(cell_sums, g.cells_y, g.cells_x, integral);
  const double inv_area = 1.0 / g.window_area_px();
  const int m = g.window_cells;
  for (int j = 0; j < g.ny; ++j) {
    const double* top = integral + j * W;
    const double* bottom = integral + (j + m) * W;
    double* o = out + j * g.nx;
    for (int i = 0; i < g.nx; ++i) o[i] = (bottom[i + m] - bottom[i] - top[i + m] + top[i]) * inv_area;
  }
}

void BackProjectWindows(const CrfGrid& g, const double* weight, double* integral, double* cells) {
  const int W = g.nx + 1;
  IntegralImage(weight, g.ny, g.nx, integral);
  // Cell (cx, cy) is covered by θ with θx in [cx − m + 1, cx] and θy in [cy − m + 1, cy].
  const int m = g.window_cells;
  for (int cy = 0; cy < g.cells_y; ++cy) {
    const int y0 = std::max(0, cy - m + 1), y1 = std::min(g.ny, cy + 1);
    for (int cx = 0; cx < g.cells_x; ++cx) {
      const int x0 = std::max(0, cx - m + 1), x1 = std::min(g.nx, cx + 1);
      cells[cy * g.cells_x + cx] = (y1 <= y0 || x1 <= x0)
                                       ? 0.0
                                       : integral[y1 * W + x1] - integral[y1 * W + x0] - integral[y0 * W + x1] +
                                             integral[y0 * W + x0];
    }
  }
}

void SeparableConvolve(const double* in, int nx, int ny, const double* kx, const double* ky, int D, double* tmp,
                       double* out) {
  // Rows: tmp(x, y) = Σ_dx kx(dx) in(x − dx, y).
  for (int y = 0; y < ny; ++y) {
    const double* r = in + y * nx;
    double* t = tmp + y * nx;
    for (int x = 0; x < nx; ++x) {
      const int lo = std::max(-D, x - (nx - 1)), hi = std::min(D, x);
      double s = 0.0;
      for (int dx = lo; dx <= hi; ++dx) s += kx[dx + D] * r[x - dx];
      t[x] = s;
    }
  }
  // Columns: out(x, y) = Σ_dy ky(dy) tmp(x, y − dy), row by row so the inner loop runs along x.
  for (int y = 0; y < ny; ++y) {
    double* o = out + y * nx;
    std::fill(o, o + nx, 0.0);
    const int lo = std::max(-D, y - (ny - 1)), hi = std::min(D, y);
    for (int dy = lo; dy <= hi; ++dy) {
      const double k = ky[dy + D];
      const double* t = tmp + (y - dy) * nx;
      for (int x = 0; x < nx; ++x) o[x] += k * t[x];
    }
  }
}

}  // namespace ttbot::perception
