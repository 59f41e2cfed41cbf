#include "sincos.hpp"

#include <cmath>

namespace violinhand::internal {
namespace {

// Reduction x = k pi/2 + r, |r| <= pi/4, with pi/2 split in two (fdlibm's pio2_1, pio2_1t):
// the high part has 33 significant bits, so k * kPiOver2High is exact for |k| < 2^20.
constexpr double kTwoOverPi = 6.36619772367581382433e-01;
constexpr double kPiOver2High = 1.57079632673412561417e+00;
constexpr double kPiOver2Low = 6.07710050650619224932e-11;
// Adding and subtracting 1.5 * 2^52 rounds a double of magnitude below 2^51 to an integer
// under the default rounding mode, without a rounding instruction SSE2 lacks.
constexpr double kRoundToInteger = 6755399441055744.0;
// Minimax polynomials on [-pi/4, pi/4] (fdlibm's __kernel_sin and __kernel_cos).
constexpr double kSin[6] = {-1.66666666666666324348e-01, 8.33333333332248946124e-03,
                            -1.98412698298579493134e-04, 2.75573137070700676789e-06,
                            -2.50507602534068634195e-08, 1.58969099521155010221e-10};
constexpr double kCos[6] = {4.16666666666666019037e-02, -1.38888888888741095749e-03,
                            2.48015872894767294178e-05, -2.75573143513906633035e-07,
                            2.08757232129817482790e-09, -1.13596475577881948265e-11};

double RoundToInteger(double x) { return (x + kRoundToInteger) - kRoundToInteger; }

// Built for AVX2 too where the compiler can choose at load time: the loop then takes four
// angles at once instead of two.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define VIOLINHAND_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VIOLINHAND_VECTOR_CLONES
#endif

VIOLINHAND_VECTOR_CLONES void ReducedSinCos(int n, const double* __restrict angles,
                                            double* __restrict cosines, double* __restrict sines) {
  for (int i = 0; i < n; ++i) {
    const double x = angles[i];
    const double k = RoundToInteger(x * kTwoOverPi);
    const double r = (x - k * kPiOver2High) - k * kPiOver2Low;
    const double z = r * r;
    const double sin_r =
        r +
        r * z *
            (kSin[0] + z * (kSin[1] + z * (kSin[2] + z * (kSin[3] + z * (kSin[4] + z * kSin[5])))));
    const double cos_r =
        1.0 - 0.5 * z +
        z * z *
            (kCos[0] + z * (kCos[1] + z * (kCos[2] + z * (kCos[3] + z * (kCos[4] + z * kCos[5])))));
    // The quadrant k mod 4, as a double in {0, 1, 2, 3}: for an integer k, (k - 1.5) / 4
    // rounds to floor(k / 4).
    const double quadrant = k - 4.0 * RoundToInteger((k - 1.5) * 0.25);
    const bool odd = quadrant == 1.0 || quadrant == 3.0;
    const double sin_magnitude = odd ? cos_r : sin_r;
    const double cos_magnitude = odd ? sin_r : cos_r;
    sines[i] = quadrant >= 2.0 ? -sin_magnitude : sin_magnitude;
    cosines[i] = (quadrant == 1.0 || quadrant == 2.0) ? -cos_magnitude : cos_magnitude;
  }
}

}  // namespace

void SinCosMany(int n, const double* angles, double* cosines, double* sines) {
  bool reducible = true;
  for (int i = 0; i < n; ++i) reducible &= std::abs(angles[i]) <= kSinCosReducedLimit;
  if (reducible) {
    ReducedSinCos(n, angles, cosines, sines);
    return;
  }
  for (int i = 0; i < n; ++i) {
    cosines[i] = std::cos(angles[i]);
    sines[i] = std::sin(angles[i]);
  }
}

}  // namespace violinhand::internal
