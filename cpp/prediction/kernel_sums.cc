#include "prediction/kernel_sums.h"

namespace ttbot::prediction {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
KernelSumsResult KernelSums(const double* f, const double* reward, int n) {
  double sum = 0.0, max = 0.0, weighted = 0.0;
  for (int i = 0; i < n; ++i) {
    sum += f[i];
    weighted += f[i] * reward[i];
    max = f[i] > max ? f[i] : max;
  }
  return {sum, max, weighted};
}

}  // namespace ttbot::prediction
