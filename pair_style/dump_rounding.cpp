/* ----------------------------------------------------------------------
   granwave: a C entry point for granwave.core.samples (ctypes): values
   rounded as a LAMMPS dump with "format float %.<digits>g" writes them
   and a reader parses them back, without formatting each one
------------------------------------------------------------------------- */

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

constexpr int MAX_EXACT_POWER = 22;    // 10^k is an exact double for k <= 22
constexpr double LOG10_2 = 0.30102999566398119521;
// a product or quotient of doubles below 10^digits errs by less than 2^-52 10^digits; a
// fractional part that close to 1/2 (plus this much) may round either way, and is formatted
constexpr double TIE_SLACK = 1e-3;

double tens[MAX_EXACT_POWER + 1];
const bool tens_ready = [] {
  double t = 1.0;
  for (double &x : tens) {
    x = t;
    t *= 10.0;
  }
  return true;
}();

/* ----------------------------------------------------------------------
   v written with %.<digits>g and read back, as the dump and its reader do
------------------------------------------------------------------------- */

double formatted(double v, int digits)
{
  char text[40];
  std::snprintf(text, sizeof(text), "%.*g", digits, v);
  return std::strtod(text, nullptr);
}

/* ----------------------------------------------------------------------
   the nearest `digits`-digit decimal m 10^-p of |v| from the product (or
   quotient) of v and an exact power of ten, then the double nearest to it by
   one correctly rounded division (or product) of exact doubles; where that
   cannot be sure, printf and strtod, as the dump and its reader do
------------------------------------------------------------------------- */

double round_one(double v, int digits, double low, double high, double margin)
{
  if (!std::isfinite(v) || v == 0.0) return v;
  const double a = std::fabs(v);
  std::uint64_t bits = 0;
  std::memcpy(&bits, &a, sizeof(a));
  const int biased = static_cast<int>(bits >> 52);    // a in [2^(biased-1023), 2^(biased-1022))
  if (biased == 0) return formatted(v, digits);       // subnormal
  // floor(log10 a) is e10 or e10 + 1
  const double lower = (biased - 1023) * LOG10_2;
  int e10 = static_cast<int>(lower);
  if (lower < e10) e10--;
  for (int attempt = 0; attempt < 2; attempt++, e10++) {
    const int p = digits - 1 - e10;
    if (p > MAX_EXACT_POWER || p < -MAX_EXACT_POWER) break;
    const double t = tens[p >= 0 ? p : -p];
    const double scaled = p >= 0 ? a * t : a / t;
    const double m = std::rint(scaled);
    if (m >= high) continue;    // e10 one too small (or |v| rounds up to 10^(e10+1))
    if (m < low || std::fabs(std::fabs(scaled - m) - 0.5) <= margin) break;
    return std::copysign(p >= 0 ? m / t : m * t, v);
  }
  return formatted(v, digits);
}

}    // namespace

extern "C" {

// out[k] = the value in[k] has once written with %.<digits>g and read back, for k < n;
// digits in [1, 15] (returns 0), else nothing is written (returns -1)
int gw_round_like_dump(const double *in, double *out, long n, int digits)
{
  if (digits < 1 || digits > 15 || !tens_ready) return -1;
  const double low = tens[digits - 1], high = tens[digits];
  const double margin = std::ldexp(high, -52) + TIE_SLACK;
  for (long k = 0; k < n; k++) out[k] = round_one(in[k], digits, low, high, margin);
  return 0;
}
}
