/* -*- c++ -*- ----------------------------------------------------------
   granwave: x^y for x in (0, 1] and one exponent y fixed at compile time,
   table-driven, within 1 ulp and about 2.5x cheaper than libm's pow.

   The unloading/reloading branches of the printed PAG law take
   (s)^1.35 once per touching contact and step; libm's pow, which must
   serve any y, was a third of a long plastic chain's run
   (docs/performance.md, "Where a reproduction's time goes").

   x = 2^-k m with m in [1, 2) and m = c_j (1 + t), c_j = 1 + j/256:
     x^y = T[k][j] (1 + t Q(t)),  T[k][j] = (2^-k c_j)^y,
   (1 + t)^y's binomial series to t^7 (0 <= t < 2^-8: the first term left
   out is < 1e-21, against 1.1e-16 for 1 ulp). T is computed at
   compile time in long double and rounded once, so the result carries
   that rounding and the final add: at most 1 ulp (tests/test_law.py).
   Outside [2^-OCTAVES, 1] (and for NaN) it is std::pow.
   LAMMPS-free, like contact_law.h, which uses it.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_BRANCH_POWER_H
#define GRANWAVE_BRANCH_POWER_H

#include <cmath>
#include <cstdint>
#include <cstring>

namespace GranWave {

class BranchPower {
 public:
  static constexpr int OCTAVES = 32;    // the table covers x >= 2^-32
  static constexpr int BINS = 256;      // c_j = 1 + j/BINS
  static constexpr int DEGREE = 7;      // (1 + t)^y to t^DEGREE

  constexpr explicit BranchPower(double y) : y_(y)
  {
    const long double ly = y;
    for (int j = 0; j < BINS; j++) {
      const long double c = 1.0L + static_cast<long double>(j) / BINS;
      c_[j] = static_cast<double>(c);    // exact
      inv_c_[j] = static_cast<double>(1.0L / c);
      const long double cy = exp_series(ly * log_series(c));
      for (int k = 0; k <= OCTAVES; k++) table_[k][j] = static_cast<double>(cy * exp2_neg(k * ly));
    }
    long double b = ly;    // binom(y, i), the coefficient of t^i, from i = 1
    for (int i = 1; i <= DEGREE; i++) {
      q_[i - 1] = static_cast<double>(b);
      b *= (ly - i) / (i + 1);
    }
  }

  double exponent() const { return y_; }

  double operator()(double x) const
  {
    if (!(x >= MIN_X && x <= 1.0)) return std::pow(x, y_);
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const int k = 1023 - static_cast<int>(bits >> 52);    // x in [2^-k, 2^(1-k)), or k = 0 at 1
    const int j = static_cast<int>((bits >> 44) & (BINS - 1));
    bits = (bits & MANTISSA) | ONE;
    double m;
    std::memcpy(&m, &bits, sizeof m);
    const double t = (m - c_[j]) * inv_c_[j];    // m - c_j exact
    double q = q_[DEGREE - 1];
    for (int i = DEGREE - 2; i >= 0; i--) q = q * t + q_[i];
    const double base = table_[k][j];
    return base + base * (t * q);
  }

 private:
  static constexpr double MIN_X = 1.0 / (1ULL << OCTAVES);
  static constexpr std::uint64_t MANTISSA = 0x000fffffffffffffULL;
  static constexpr std::uint64_t ONE = 0x3ff0000000000000ULL;
  static constexpr long double LN2 = 0.693147180559945309417232121458176568L;

  // ln c for c in [1, 2): 2 atanh(z), z = (c - 1)/(c + 1) <= 1/3, to z^61 (< 1e-29)
  static constexpr long double log_series(long double c)
  {
    const long double z = (c - 1.0L) / (c + 1.0L), z2 = z * z;
    long double sum = 0.0L, p = z;
    for (int n = 0; n <= 30; n++) {
      sum += p / (2 * n + 1);
      p *= z2;
    }
    return 2.0L * sum;
  }

  // e^u for |u| <= 1: Taylor to u^27 (< 1e-28)
  static constexpr long double exp_series(long double u)
  {
    long double sum = 1.0L, p = 1.0L;
    for (int n = 1; n <= 27; n++) {
      p *= u / n;
      sum += p;
    }
    return sum;
  }

  // 2^-v for v >= 0: the power of two of floor(v) exactly, the fraction by exp_series
  static constexpr long double exp2_neg(long double v)
  {
    long double scale = 1.0L;
    while (v >= 1.0L) {
      v -= 1.0L;
      scale *= 0.5L;
    }
    return scale * exp_series(-v * LN2);
  }

  double y_ = 0.0;
  double c_[BINS] = {};
  double inv_c_[BINS] = {};
  double q_[DEGREE] = {};
  double table_[OCTAVES + 1][BINS] = {};
};

}    // namespace GranWave

#endif
