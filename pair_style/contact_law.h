/* -*- c++ -*- ----------------------------------------------------------
   granwave: normal contact laws for elastic-perfectly-plastic spheres.

   LAMMPS-free on purpose: the pair style gran/ep, the C API used by the
   Python package (law_capi.cpp) and the unit tests all evaluate the law
   through this one header, so it is written exactly once.

   Models
     PAG       Pal, Awasthi & Geubelle, Granular Matter 15 (2013) 747,
               Eqs. 2-3 (Hertz to yield), 14-15 (plastic loading),
               16-17 (elastic unloading/reloading, residual overlap).
     THORNTON  Thornton, J. Appl. Mech. 64 (1997) 383, as Eqs. 4-6 of the
               paper, with the limiting pressure p_y (see pressure option).
     HERTZ     F = 4/3 E* sqrt(R*) alpha^(3/2), reversible.

   Every quantity is in the caller's consistent unit system.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_CONTACT_LAW_H
#define GRANWAVE_CONTACT_LAW_H

#include <cmath>
#include <cstring>
#include <iterator>
#include <string>

#include "branch_power.h"

namespace GranWave {

enum class Model : int { PAG = 0, THORNTON = 1, HERTZ = 2 };

// which form of the PAG law: the equations as printed, or the
// continuous variant with non-negative dissipation (docs/pair_gran_ep.md)
enum class PagForm : int { PRINTED = 0, CONTINUOUS = 1 };

// which pressure multiplies the Thornton plastic line and Eq. 6
enum class ThorntonPressure : int { P_Y = 0, SIGMA_Y = 1 };

// how a record keeps the work of loading above yield: the loading curve's integral to alpha_max
// in closed form (named gauss, as scripts pass it), or the trapezoids of the steps' end forces
// (docs/pair_gran_ep.md, "loading_work")
enum class LoadingWork : int { GAUSS = 0, TRAPEZOID = 1 };

/* ----------------------------------------------------------------------
   names of the enumerators above, in their order: the pair style parses
   them (pair_coeff, pair_style keywords) and the C API hands them to
   Python, so each list is written here and nowhere else
------------------------------------------------------------------------- */

inline constexpr const char *MODEL_NAMES[] = {"pag", "thornton", "hertz"};
inline constexpr const char *PAG_FORM_NAMES[] = {"printed", "continuous"};
inline constexpr const char *THORNTON_PRESSURE_NAMES[] = {"p_y", "sigma_y"};
inline constexpr const char *LOADING_WORK_NAMES[] = {"gauss", "trapezoid"};

// effective modulus E* of two spheres in Hertz contact, 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2;
// of one material exactly E / (2 (1 - nu^2))
inline double effective_modulus(double e1, double nu1, double e2, double nu2)
{
  if (e1 == e2 && nu1 == nu2) return e1 / (2.0 * (1.0 - nu1 * nu1));
  return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

static_assert(std::size(MODEL_NAMES) == static_cast<int>(Model::HERTZ) + 1);
static_assert(std::size(PAG_FORM_NAMES) == static_cast<int>(PagForm::CONTINUOUS) + 1);
static_assert(std::size(THORNTON_PRESSURE_NAMES) ==
              static_cast<int>(ThorntonPressure::SIGMA_Y) + 1);
static_assert(std::size(LOADING_WORK_NAMES) == static_cast<int>(LoadingWork::TRAPEZOID) + 1);

// index of name in names, or -1
template <std::size_t N> int name_index(const char *const (&names)[N], const char *name)
{
  for (std::size_t k = 0; k < N; k++)
    if (std::strcmp(names[k], name) == 0) return static_cast<int>(k);
  return -1;
}

// the names as a phrase for messages: "a, b or c"
template <std::size_t N> std::string name_choices(const char *const (&names)[N])
{
  std::string out;
  for (std::size_t k = 0; k < N; k++) {
    if (k > 0) out += (k + 1 == N) ? " or " : ", ";
    out += names[k];
  }
  return out;
}

/* ----------------------------------------------------------------------
   constants of the PAG fit (paper Sect. 2.2) and of the continuous form
------------------------------------------------------------------------- */

namespace Pag {
  constexpr double PY_OVER_SIGMAY = 1.60;    // p_y = 1.60 sigma_y (nu = 0.3)
  constexpr double C1 = 2.48;                // plateau of pbar/sigma_y, Eq. 8
  constexpr double C2 = 0.098;               // pressure transition rate, Eq. 8
  constexpr double C3 = 1.14;                // area power law, Eq. 10
  constexpr double C4 = 2.37;                // area linear slope, Eq. 10
  constexpr double C5 = 59.96;               // area linear offset, Eq. 10
  constexpr double ALPHA0 = 177.6;           // area law switch, Eq. 10
  constexpr double C6 = 0.95;                // residual slope, Eq. 13/17
  constexpr double C7 = 25.94;               // residual offset, Eq. 13/17
  constexpr double C8 = 0.015;               // residual transition rate
  constexpr double N_UNLOAD = 1.35;          // unloading exponent, Eq. 16
  constexpr double P0_PRINTED = 1.07;        // pbar/sigma_y at yield, Eq. 14
  constexpr double C7_MINUS_C6_PRINTED = 25.0;    // Eq. 17 prints 25.0
  // continuous form: pbar(1) = 2/3 p_y exactly (Eq. 7 before rounding)
  constexpr double P0_CONTINUOUS = 2.0 * PY_OVER_SIGMAY / 3.0;
  constexpr double N_HERTZ = 1.5;
}    // namespace Pag

// (s)^N_UNLOAD of the printed branches, the law's most frequent power (branch_power.h)
inline constexpr BranchPower UNLOAD_POWER{Pag::N_UNLOAD};

/* ----------------------------------------------------------------------
   coefficients of the series that integrates the PAG plastic curve
   (ContactLaw::pag_series): c_n = 1 / (s (s+1) ... (s+n)), s = C3 + 1, and
   for each bin of x (width 1/BINS_PER_UNIT) the last term it needs: the
   terms are positive, and past n > 2x each is less than half the one
   before, so the sum stops where a term at the bin's top falls below
   1e-17 of the sum at its bottom
------------------------------------------------------------------------- */

struct PagSeries {
  static constexpr int NTERM = 120;
  static constexpr int BINS_PER_UNIT = 4;
  static constexpr int NBIN = 4 * 40;    // x < 40: at < 408, above both area-law switches
  double c[NTERM] = {};
  int last[NBIN] = {};

  constexpr PagSeries()
  {
    const double s = Pag::C3 + 1.0;
    c[0] = 1.0 / s;
    for (int n = 1; n < NTERM; n++) c[n] = c[n - 1] / (s + n);
    for (int k = 0; k < NBIN; k++) {
      const double lo = static_cast<double>(k) / BINS_PER_UNIT, hi = lo + 1.0 / BINS_PER_UNIT;
      double sum_lo = 0.0, pow_lo = 1.0, pow_hi = 1.0;
      int n = 0;
      for (; n < NTERM - 1; n++) {
        sum_lo += c[n] * pow_lo;
        if (n > 2.0 * hi && c[n] * pow_hi < 1e-17 * sum_lo) break;
        pow_lo *= lo;
        pow_hi *= hi;
      }
      last[k] = n;
    }
  }
};

inline constexpr PagSeries PAG_SERIES{};

/* ----------------------------------------------------------------------
   state of an unloading/reloading branch, fixed by alpha_max:
   F = f_max ((alpha - alpha_r)/(alpha_max - alpha_r))^n  for alpha > alpha_r
------------------------------------------------------------------------- */

struct Branch {
  double alpha_max = 0.0;    // largest overlap reached
  double f_max = 0.0;        // loading force at alpha_max
  double alpha_r = 0.0;      // residual overlap (zero force below it)
  double n = 1.5;            // unloading exponent
};

/* ----------------------------------------------------------------------
   one law: material of a type pair plus the options; per-contact values
   depend on R* only through alpha_y = ky R* and F_y = kf R*^2
------------------------------------------------------------------------- */

class ContactLaw {
 public:
  ContactLaw() = default;
  ContactLaw(Model model, double estar, double sigma_y, PagForm form = PagForm::PRINTED,
             ThorntonPressure tp = ThorntonPressure::P_Y,
             LoadingWork lw = LoadingWork::GAUSS) :
      model_(model), form_(form), loading_work_(lw), estar_(estar), sigma_y_(sigma_y)
  {
    const double py = Pag::PY_OVER_SIGMAY * sigma_y;
    const double r = py / estar;
    ky_ = 0.25 * M_PI * M_PI * r * r;                       // Eq. 2 / R*
    kf_ = 4.0 / 3.0 * estar * ky_ * std::sqrt(ky_);         // Eq. 3 / R*^2
    const bool cont = (form == PagForm::CONTINUOUS);
    p0_ = cont ? Pag::P0_CONTINUOUS : Pag::P0_PRINTED;
    if (cont) {
      // area law made continuous: the line of slope C4 tangent to alpha^C3
      alpha0_ = std::pow(Pag::C4 / Pag::C3, 1.0 / (Pag::C3 - 1.0));
      c5_ = Pag::C4 * alpha0_ - std::pow(alpha0_, Pag::C3);
      c7c6_ = Pag::C7 - Pag::C6;
    } else {
      alpha0_ = Pag::ALPHA0;
      c5_ = Pag::C5;
      c7c6_ = Pag::C7_MINUS_C6_PRINTED;
    }
    thornton_p_ = (tp == ThorntonPressure::P_Y) ? py : sigma_y;
    // the plastic work's values at yield and at the area-law switch, in units of A_y alpha_y
    // sigma_y (pag_work_power's and pag_work_line's lower limits)
    work_at_yield_ = pag_work_power(1.0, 1.0, 1.0);
    const PagPoint s = pag_point(alpha0_);
    work_power_to_switch_ = pag_work_power(alpha0_, std::pow(alpha0_, Pag::C3), s.decay) -
        work_at_yield_;
    work_line_at_switch_ = pag_work_line(alpha0_, s.decay);
  }

  Model model() const { return model_; }
  PagForm form() const { return form_; }
  double estar() const { return estar_; }
  double sigma_y() const { return sigma_y_; }
  bool elastic() const { return model_ == Model::HERTZ; }
  double alpha_y(double rstar) const { return ky_ * rstar; }
  double force_y(double rstar) const { return kf_ * rstar * rstar; }
  // switch of the area law in alpha/alpha_y (177.6 printed)
  double area_switch() const { return alpha0_; }

  /* --------------------------------------------------------------------
     force on the first-loading curve at overlap alpha > 0
  ----------------------------------------------------------------------- */

  double loading_force(double rstar, double alpha) const
  {
    if (model_ == Model::HERTZ) return 4.0 / 3.0 * estar_ * std::sqrt(rstar * alpha) * alpha;
    const double ay = ky_ * rstar;
    const double fy = kf_ * rstar * rstar;
    const double at = alpha / ay;
    if (at <= 1.0) return fy * at * std::sqrt(at);
    if (model_ == Model::THORNTON) return fy + M_PI * thornton_p_ * rstar * (alpha - ay);
    return pag_force(rstar, pag_point(at));
  }

  /* --------------------------------------------------------------------
     force on the first-loading curve at overlap alpha > 0 and the work
     int_0^alpha F of the curve up to there, in closed form (see work_to)
  ----------------------------------------------------------------------- */

  struct Loading {
    double force;
    double work;
  };

  Loading loading(double rstar, double alpha) const
  {
    const double at = alpha / (ky_ * rstar);    // loading_force's test of yield
    if (model_ != Model::PAG || at <= 1.0) {
      const double force = loading_force(rstar, alpha);
      return {force, closed_work(rstar, alpha, force)};
    }
    const PagPoint p = pag_point(at);
    return {pag_force(rstar, p), pag_work(rstar, p)};
  }

  /* --------------------------------------------------------------------
     unloading branch that starts at alpha_max on the loading curve
  ----------------------------------------------------------------------- */

  Branch branch(double rstar, double alpha_max) const
  {
    return branch_from(rstar, alpha_max, loading_force(rstar, alpha_max));
  }

  // the same, also setting *work to int_0^alpha_max F of the loading curve
  Branch branch(double rstar, double alpha_max, double *work) const
  {
    const Loading l = loading(rstar, alpha_max);
    *work = l.work;
    return branch_from(rstar, alpha_max, l.force);
  }

  // the branch given f_max = loading_force(rstar, alpha_max)
  Branch branch_from(double rstar, double alpha_max, double f_max) const
  {
    Branch b;
    b.alpha_max = alpha_max;
    b.f_max = f_max;
    const double ay = ky_ * rstar;
    if (model_ == Model::HERTZ || alpha_max <= ay) return b;    // Hertz: alpha_r 0, n 3/2
    if (model_ == Model::THORNTON) {
      // Eq. 6: R_p* = 4E*/(3F) ((2F + F_y)/(2 pi p))^(3/2); alpha_p from Eq. 5 at alpha_max
      const double fy = kf_ * rstar * rstar;
      const double q = (2.0 * b.f_max + fy) / (2.0 * M_PI * thornton_p_);
      const double rp = 4.0 * estar_ / (3.0 * b.f_max) * q * std::sqrt(q);
      const double span = std::cbrt(std::pow(3.0 * b.f_max / (4.0 * estar_ * std::sqrt(rp)), 2.0));
      b.alpha_r = alpha_max - span;
      return b;
    }
    const double at = alpha_max / ay;
    const double decay = std::exp(-Pag::C8 * (at - 1.0));
    b.alpha_r = ay * (Pag::C6 * at - Pag::C7 + c7c6_ * decay);    // Eq. 17 (or Eq. 13)
    if (form_ == PagForm::CONTINUOUS) b.n = Pag::N_UNLOAD + (Pag::N_HERTZ - Pag::N_UNLOAD) * decay;
    else b.n = Pag::N_UNLOAD;
    return b;
  }

  /* --------------------------------------------------------------------
     force and stored elastic energy on an unloading branch at alpha
  ----------------------------------------------------------------------- */

  static double branch_force(const Branch &b, double alpha)
  {
    if (alpha <= b.alpha_r) return 0.0;
    const double s = (alpha - b.alpha_r) / (b.alpha_max - b.alpha_r);
    return b.f_max * power(s, b.n);
  }

  static double branch_energy(const Branch &b, double alpha)
  {
    return branch_energy(b, alpha, branch_force(b, alpha));
  }

  // the same, given the branch force at alpha: E = F (alpha - alpha_r) / (n + 1), no pow()
  static double branch_energy(const Branch &b, double alpha, double force)
  {
    if (alpha <= b.alpha_r) return 0.0;
    return force * (alpha - b.alpha_r) / (b.n + 1.0);
  }

  // energy the branch gives back from alpha_max: f_max (alpha_max - alpha_r) / (n + 1)
  static double branch_capacity(const Branch &b)
  {
    return b.f_max * (b.alpha_max - b.alpha_r) / (b.n + 1.0);
  }

  /* --------------------------------------------------------------------
     work of the loading curve from 0 to alpha > 0, int_0^alpha F, exact:
     Hertz part 2/5 F alpha; Thornton's line a polynomial; PAG's plastic
     curve (Eq. 14) through the incomplete gamma function (pag_series),
     relative error ~1e-16 (docs/pair_gran_ep.md, Energy)
  ----------------------------------------------------------------------- */

  double work_to(double rstar, double alpha) const
  {
    return loading(rstar, alpha).work;
  }

  /* --------------------------------------------------------------------
     work of the loading curve from alpha_a to alpha_b (zero if alpha_b <= alpha_a)
  ----------------------------------------------------------------------- */

  double loading_work(double rstar, double alpha_a, double alpha_b) const
  {
    if (alpha_a < 0.0) alpha_a = 0.0;    // no force, no work, while apart
    if (alpha_b <= alpha_a) return 0.0;
    const double below = (alpha_a > 0.0) ? work_to(rstar, alpha_a) : 0.0;
    return work_to(rstar, alpha_b) - below;
  }

  /* --------------------------------------------------------------------
     loading_work trapezoid, for PAG: the work a record adds when alpha_max
     grows from alpha_a to alpha_b, f_a and f_b being loading_force() there
     (f_a unused if alpha_a is 0): the Hertz part below yield in closed form,
     above it (f + f_b)/2 (alpha_b - alpha) from alpha_a or from the plastic
     side of yield, the rule of velocity Verlet's own work on the beads.
     Thornton's line and Hertz integrate exactly by that rule, so for them
     trapezoid() is false and their records keep work_to()
  ----------------------------------------------------------------------- */

  bool trapezoid() const
  {
    return loading_work_ == LoadingWork::TRAPEZOID && model_ == Model::PAG;
  }

  double trapezoid_work(double rstar, double alpha_a, double f_a, double alpha_b,
                        double f_b) const
  {
    if (alpha_a < 0.0) alpha_a = f_a = 0.0;    // no force, no work, while apart
    if (alpha_b <= alpha_a) return 0.0;
    const double ay = ky_ * rstar;
    double work = 0.0;
    if (alpha_a < ay) {    // Hertz part: int F = 2/5 F alpha, f_a on the Hertz curve
      if (alpha_b <= ay) return 0.4 * (f_b * alpha_b - f_a * alpha_a);
      work = 0.4 * (kf_ * rstar * rstar * ay - f_a * alpha_a);
      // from the plastic side of yield, where the printed form's force jumps (by 0.3 %)
      alpha_a = ay;
      f_a = pag_force(rstar, pag_point(1.0));
    }
    return work + 0.5 * (f_a + f_b) * (alpha_b - alpha_a);
  }

  /* --------------------------------------------------------------------
     energy dissipated by a contact whose largest overlap is alpha_max
  ----------------------------------------------------------------------- */

  double dissipation(double rstar, double alpha_max) const
  {
    double work;
    const Branch b = branch(rstar, alpha_max, &work);
    return work - branch_capacity(b);
  }

  // x^y for x in [0, 1]; sqrt for the Hertz exponent, a table for the printed branches'
  static double power(double x, double y)
  {
    if (y == 1.5) return x * std::sqrt(x);
    if (y == UNLOAD_POWER.exponent()) return UNLOAD_POWER(x);
    return std::pow(x, y);
  }

 private:
  // loading()'s work where it is a polynomial: below yield (and for Hertz) 2/5 F alpha;
  // Thornton's line above yield 2/5 F_y alpha_y + F_y u + pi p R* u^2 / 2, u = alpha - alpha_y
  double closed_work(double rstar, double alpha, double force) const
  {
    const double ay = ky_ * rstar;
    if (model_ == Model::HERTZ || alpha / ay <= 1.0) return 0.4 * (force * alpha);
    const double fy = kf_ * rstar * rstar;
    const double u = alpha - ay;
    return 0.4 * fy * ay + fy * u + 0.5 * M_PI * thornton_p_ * rstar * u * u;
  }

  // a point of the PAG plastic curve, at = alpha/alpha_y > 1: exp(-C2 (at - 1)) and A/A_y
  struct PagPoint {
    double at, decay, area;
  };

  PagPoint pag_point(double at) const { return {at, pag_decay(at), pag_area(at)}; }

  // Eq. 14: F = pbar A, A_y = pi R* alpha_y (Eqs. 8, 10, 15 for the factors)
  double pag_force(double rstar, const PagPoint &p) const
  {
    return sigma_y_ * M_PI * rstar * (ky_ * rstar) * (pag_pressure(p.decay) * p.area);
  }

  // pag_force's factors: exp(-C2 (at - 1)); pbar/sigma_y from that; A/A_y
  static double pag_decay(double at) { return std::exp(-Pag::C2 * (at - 1.0)); }
  double pag_pressure(double decay) const { return Pag::C1 - (Pag::C1 - p0_) * decay; }
  double pag_area(double at) const
  {
    return (at < alpha0_) ? std::pow(at, Pag::C3) : Pag::C4 * at - c5_;
  }

  /* --------------------------------------------------------------------
     work of the loading curve to a plastic point: the Hertz part to yield,
     2/5 F_y alpha_y, plus the plastic curve's integral from yield, in units
     of sigma_y A_y alpha_y the primitive of pbar/sigma_y A/A_y over at
  ----------------------------------------------------------------------- */

  double pag_work(double rstar, const PagPoint &p) const
  {
    const double ay = ky_ * rstar;
    const double hertz = 0.4 * kf_ * rstar * rstar * ay;
    const double plastic = (p.at < alpha0_)
        ? pag_work_power(p.at, p.area, p.decay) - work_at_yield_
        : work_power_to_switch_ + pag_work_line(p.at, p.decay) - work_line_at_switch_;
    return hertz + sigma_y_ * M_PI * rstar * ay * ay * plastic;
  }

  // a primitive of (C1 - (C1 - p0) e^{-C2 (u - 1)}) u^C3: with s = C3 + 1,
  // C1 u^s / s - (C1 - p0) e^{C2} C2^-s gamma(s, C2 u), and e^{C2} C2^-s gamma(s, C2 u) =
  // u^s e^{-C2 (u - 1)} pag_series(C2 u); u_c3 = u^C3, decay = e^{-C2 (u - 1)}
  double pag_work_power(double u, double u_c3, double decay) const
  {
    const double us = u * u_c3;
    return Pag::C1 * us / (Pag::C3 + 1.0) - (Pag::C1 - p0_) * us * decay * pag_series(Pag::C2 * u);
  }

  // a primitive of (C1 - (C1 - p0) e^{-C2 (u - 1)}) (C4 u - c5), elementary
  double pag_work_line(double u, double decay) const
  {
    const double line = Pag::C1 * (0.5 * Pag::C4 * u * u - c5_ * u);
    return line + (Pag::C1 - p0_) * decay * ((Pag::C4 * u - c5_) / Pag::C2 +
                                             Pag::C4 / (Pag::C2 * Pag::C2));
  }

  // sum_n x^n / (s (s+1) ... (s+n)), s = C3 + 1 (gamma(s, x) = x^s e^-x times this), for
  // 0 <= x < C2 alpha0 (< 19): Horner on the terms PagSeries says x's bin needs
  static double pag_series(double x)
  {
    const int bin = static_cast<int>(x * PagSeries::BINS_PER_UNIT);
    const int last = PAG_SERIES.last[bin < PagSeries::NBIN ? bin : PagSeries::NBIN - 1];
    double sum = PAG_SERIES.c[last];
    for (int n = last - 1; n >= 0; --n) sum = sum * x + PAG_SERIES.c[n];
    return sum;
  }

  Model model_ = Model::HERTZ;
  PagForm form_ = PagForm::PRINTED;
  LoadingWork loading_work_ = LoadingWork::GAUSS;
  double estar_ = 0.0, sigma_y_ = 0.0;
  double ky_ = 0.0, kf_ = 0.0;    // alpha_y / R*, F_y / R*^2
  double p0_ = Pag::P0_PRINTED, alpha0_ = Pag::ALPHA0, c5_ = Pag::C5;
  double c7c6_ = Pag::C7_MINUS_C6_PRINTED;
  double thornton_p_ = 0.0;
  // pag_work's constants (set by the constructor)
  double work_at_yield_ = 0.0, work_power_to_switch_ = 0.0, work_line_at_switch_ = 0.0;
};

}    // namespace GranWave

#endif
