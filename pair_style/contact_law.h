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

namespace GranWave {

enum class Model : int { PAG = 0, THORNTON = 1, HERTZ = 2 };

// which form of the PAG law: the equations as printed, or the
// continuous variant with non-negative dissipation (docs/pair_gran_ep.md)
enum class PagForm : int { PRINTED = 0, CONTINUOUS = 1 };

// which pressure multiplies the Thornton plastic line and Eq. 6
enum class ThorntonPressure : int { P_Y = 0, SIGMA_Y = 1 };

/* ----------------------------------------------------------------------
   names of the enumerators above, in their order: the pair style parses
   them (pair_coeff, pair_style keywords) and the C API hands them to
   Python, so each list is written here and nowhere else
------------------------------------------------------------------------- */

inline constexpr const char *MODEL_NAMES[] = {"pag", "thornton", "hertz"};
inline constexpr const char *PAG_FORM_NAMES[] = {"printed", "continuous"};
inline constexpr const char *THORNTON_PRESSURE_NAMES[] = {"p_y", "sigma_y"};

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
             ThorntonPressure tp = ThorntonPressure::P_Y) :
      model_(model), form_(form), estar_(estar), sigma_y_(sigma_y)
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
    return sigma_y_ * M_PI * rstar * ay * pag_shape(at);    // Eq. 14, A_y = pi R* alpha_y
  }

  /* --------------------------------------------------------------------
     unloading branch that starts at alpha_max on the loading curve
  ----------------------------------------------------------------------- */

  Branch branch(double rstar, double alpha_max) const
  {
    Branch b;
    b.alpha_max = alpha_max;
    b.f_max = loading_force(rstar, alpha_max);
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
     work of the loading curve from alpha_a to alpha_b (zero if alpha_b <= alpha_a):
     closed form where there is one, 5-point Gauss-Legendre otherwise
  ----------------------------------------------------------------------- */

  double loading_work(double rstar, double alpha_a, double alpha_b) const
  {
    if (alpha_a < 0.0) alpha_a = 0.0;    // no force, no work, while apart
    if (alpha_b <= alpha_a) return 0.0;
    const double ay = ky_ * rstar;
    double work = 0.0;
    if (alpha_a < ay) {    // Hertz part: int F = 2/5 F alpha
      const double top = (alpha_b < ay) ? alpha_b : ay;
      work += 0.4 * (loading_force(rstar, top) * top - loading_force(rstar, alpha_a) * alpha_a);
      if (alpha_b <= ay) return work;
      alpha_a = ay;
    }
    if (model_ == Model::HERTZ) {
      return work + 0.4 * (loading_force(rstar, alpha_b) * alpha_b -
                           loading_force(rstar, alpha_a) * alpha_a);
    }
    if (model_ == Model::THORNTON) {
      const double fy = kf_ * rstar * rstar;
      const double k = M_PI * thornton_p_ * rstar;
      const double ua = alpha_a - ay, ub = alpha_b - ay;
      return work + fy * (ub - ua) + 0.5 * k * (ub * ub - ua * ua);
    }
    // PAG plastic part, piecewise smooth with a kink at the area-law switch
    const double kink = alpha0_ * ay;
    if (alpha_a < kink && alpha_b > kink) {
      work += gauss(rstar, alpha_a, kink);
      alpha_a = kink;
    }
    return work + gauss(rstar, alpha_a, alpha_b);
  }

  /* --------------------------------------------------------------------
     energy dissipated by a contact whose largest overlap is alpha_max
  ----------------------------------------------------------------------- */

  double dissipation(double rstar, double alpha_max) const
  {
    const Branch b = branch(rstar, alpha_max);
    return loading_work(rstar, 0.0, alpha_max) - branch_capacity(b);
  }

  // x^y for x in [0, 1]; sqrt for the Hertz exponent that recurs
  static double power(double x, double y)
  {
    if (y == 1.5) return x * std::sqrt(x);
    return std::pow(x, y);
  }

 private:
  // pbar(at)/sigma_y * A(at)/A_y for at > 1 (Eqs. 8, 10, 14, 15)
  double pag_shape(double at) const { return pag_pressure(pag_decay(at)) * pag_area(at); }

  // its factors: exp(-C2 (at - 1)); pbar/sigma_y from that; A/A_y
  static double pag_decay(double at) { return std::exp(-Pag::C2 * (at - 1.0)); }
  double pag_pressure(double decay) const { return Pag::C1 - (Pag::C1 - p0_) * decay; }
  double pag_area(double at) const
  {
    return (at < alpha0_) ? std::pow(at, Pag::C3) : Pag::C4 * at - c5_;
  }

  // 5-point Gauss-Legendre on sub-intervals no wider than alpha_y (relative error < 1e-10)
  // of the PAG loading curve (its only caller, loading_work): loading_force's PAG branches
  // with their factors taken out of the loop, the same operations in the same order
  double gauss(double rstar, double a, double b) const
  {
    static constexpr double X[5] = {0.0, 0.5384693101056831, -0.5384693101056831,
                                    0.9061798459386640, -0.9061798459386640};
    static constexpr double W[5] = {0.5688888888888889, 0.4786286704993665,
                                    0.4786286704993665, 0.2369268850561891,
                                    0.2369268850561891};
    const double ay = ky_ * rstar;
    const double fy = kf_ * rstar * rstar;
    const double scale = sigma_y_ * M_PI * rstar * ay;    // Eq. 14, as in loading_force
    const int nsub = 1 + static_cast<int>((b - a) / ay);
    const double h = (b - a) / nsub;
    const double half = 0.5 * h;
    double sum = 0.0;
    for (int k = 0; k < nsub; ++k) {
      const double mid = a + (k + 0.5) * h;
      // the libm calls of the five points batched (fewer spills), then summed in order
      double at[5], decay[5], area[5];
      for (int q = 0; q < 5; ++q) at[q] = (mid + half * X[q]) / ay;
      for (int q = 0; q < 5; ++q) decay[q] = pag_decay(at[q]);
      for (int q = 0; q < 5; ++q) area[q] = pag_area(at[q]);
      for (int q = 0; q < 5; ++q) {
        const double f = (at[q] <= 1.0) ? fy * at[q] * std::sqrt(at[q])
                                        : scale * (pag_pressure(decay[q]) * area[q]);
        sum += W[q] * f;
      }
    }
    return 0.5 * h * sum;
  }

  Model model_ = Model::HERTZ;
  PagForm form_ = PagForm::PRINTED;
  double estar_ = 0.0, sigma_y_ = 0.0;
  double ky_ = 0.0, kf_ = 0.0;    // alpha_y / R*, F_y / R*^2
  double p0_ = Pag::P0_PRINTED, alpha0_ = Pag::ALPHA0, c5_ = Pag::C5;
  double c7c6_ = Pag::C7_MINUS_C6_PRINTED;
  double thornton_p_ = 0.0;
};

}    // namespace GranWave

#endif
