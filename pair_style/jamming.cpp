/* ----------------------------------------------------------------------
   granwave: a C entry point for granwave.packing.jam (ctypes): disks
   jammed under a pressure by FIRE minimisation (Bitzek et al. 2006) of
   harmonic overlaps between a floor at y = 0, side walls at x = 0 and the
   width (or periodic across) and a lid whose height is a degree of
   freedom pressed down by the pressure, the pressure lowered stage by
   stage towards the jamming point; LAMMPS-free
------------------------------------------------------------------------- */

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

// units: unit contact stiffness and unit masses; lengths as the caller gives them (granwave
// gives them in mean diameters), forces are stiffness times length, pressures force per length

// FIRE's settings (Bitzek et al. 2006; the half step back on uphill steps of Guenole et al.
// 2020): the time step starts at DT0 (a twentieth of a contact's period 2 pi) and grows to
// DT_MAX while the motion runs downhill for more than N_MIN steps
constexpr double DT0 = 0.05;
constexpr double DT_MAX = 10.0 * DT0;
constexpr int N_MIN = 5;
constexpr double F_INC = 1.1, F_DEC = 0.5, ALPHA0 = 0.1, F_ALPHA = 0.99;
constexpr double SKIN = 0.3;    // of the largest radius: pairs listed this far beyond contact

/* ----------------------------------------------------------------------
   the disks, their pair list and the minimisation of one stage
------------------------------------------------------------------------- */

class Jam {
 public:
  // the disks in rows of cells, left to right, so that neighbours are near in memory
  Jam(const double *x, const double *y, const double *radius, long n, double width,
      bool periodic, double height) :
      n_(n), width_(width), periodic_(periodic), h_(height), order_(n), x_(n), y_(n), r_(n),
      fx_(n), fy_(n), vx_(n), vy_(n), x0_(n), y0_(n)
  {
    for (long i = 0; i < n; ++i) rmax_ = std::max(rmax_, radius[i]);
    const double reach = (2.0 + SKIN) * rmax_;
    for (long i = 0; i < n; ++i) order_[i] = i;
    std::stable_sort(order_.begin(), order_.end(), [&](long a, long b) {
      const double ra = std::floor(y[a] / reach), rb = std::floor(y[b] / reach);
      return ra < rb || (ra == rb && x[a] < x[b]);
    });
    for (long k = 0; k < n; ++k) {
      x_[k] = x[order_[k]];
      y_[k] = y[order_[k]];
      r_[k] = radius[order_[k]];
    }
    lid_mass_ = width;    // a row of disks under the lid (lengths in diameters)
    build();
  }

  double height() const { return h_; }

  // the centres, in the order given (x in [0, width) if periodic)
  void centres(double *x, double *y) const
  {
    for (long k = 0; k < n_; ++k) {
      double xk = x_[k];
      if (periodic_) {    // as numpy's mod: exact
        xk = std::fmod(xk, width_);
        if (xk < 0.0) xk += width_;
      }
      x[order_[k]] = xk;
      y[order_[k]] = y_[k];
    }
  }

  // minimise the enthalpy at pressure p until every force is below ftol p (a contact's
  // force at that pressure is about p times a diameter: ftol is relative to it); the FIRE
  // iterations taken, or -1 after max_iterations (why then says what happened)
  long minimise(double p, double ftol, long max_iterations, char *why, long why_len)
  {
    std::fill(vx_.begin(), vx_.end(), 0.0);
    std::fill(vy_.begin(), vy_.end(), 0.0);
    double vh = 0.0, dt = DT0, alpha = ALPHA0;
    int downhill = 0;
    double fh = forces(p);
    const double tol = ftol * p;
    for (long it = 0; it < max_iterations; ++it) {
      if (largest_force(fh) < tol) return it;
      double power = fh * vh, vv = lid_mass_ * vh * vh, ff = fh * fh / lid_mass_;
      for (long i = 0; i < n_; ++i) {
        power += fx_[i] * vx_[i] + fy_[i] * vy_[i];
        vv += vx_[i] * vx_[i] + vy_[i] * vy_[i];
        ff += fx_[i] * fx_[i] + fy_[i] * fy_[i];
      }
      if (!std::isfinite(ff + vv + h_)) {    // a NaN or inf anywhere shows here
        std::snprintf(why, why_len, "the forces are not finite after %ld iterations at "
                      "pressure %g", it, p);
        return -1;
      }
      if (power > 0.0) {    // downhill: steer the velocity towards the force
        const double mix = (ff > 0.0) ? alpha * std::sqrt(vv / ff) : 0.0;
        for (long i = 0; i < n_; ++i) {
          vx_[i] = (1.0 - alpha) * vx_[i] + mix * fx_[i];
          vy_[i] = (1.0 - alpha) * vy_[i] + mix * fy_[i];
        }
        vh = (1.0 - alpha) * vh + mix * fh / lid_mass_;
        if (++downhill > N_MIN) {
          dt = std::min(dt * F_INC, DT_MAX);
          alpha *= F_ALPHA;
        }
      } else {    // uphill: half a step back, stop, smaller steps
        downhill = 0;
        dt *= F_DEC;
        alpha = ALPHA0;
        for (long i = 0; i < n_; ++i) {
          x_[i] -= 0.5 * dt * vx_[i];
          y_[i] -= 0.5 * dt * vy_[i];
          vx_[i] = vy_[i] = 0.0;
        }
        h_ -= 0.5 * dt * vh;
        vh = 0.0;
      }
      // semi-implicit Euler
      double moved = 0.0;
      for (long i = 0; i < n_; ++i) {
        vx_[i] += dt * fx_[i];
        vy_[i] += dt * fy_[i];
        x_[i] += dt * vx_[i];
        y_[i] += dt * vy_[i];
        const double ux = x_[i] - x0_[i], uy = y_[i] - y0_[i];
        moved = std::max(moved, ux * ux + uy * uy);
      }
      vh += dt * fh / lid_mass_;
      h_ += dt * vh;
      if (moved > 0.25 * SKIN * SKIN * rmax_ * rmax_) build();
      fh = forces(p);
    }
    std::snprintf(why, why_len, "not at rest after %ld iterations at pressure %g (largest "
                  "force %.3g of a contact's)", max_iterations, p, largest_force(fh) / p);
    return -1;
  }

 private:
  long n_;
  double width_;
  bool periodic_;
  double h_, rmax_ = 0.0, lid_mass_ = 1.0;
  std::vector<long> order_;    // the k-th disk here is disk order_[k] of the caller's
  std::vector<double> x_, y_, r_, fx_, fy_, vx_, vy_, x0_, y0_;
  struct Pair {
    long i, j;
    double reach;    // r_i + r_j
  };
  std::vector<Pair> pairs_;    // disks within 2 rmax + skin

  double dx(double a, double b) const
  {
    double d = a - b;
    if (periodic_) d -= width_ * std::nearbyint(d / width_);
    return d;
  }

  // the largest force component on a disk, and the lid's share per disk under it
  double largest_force(double fh) const
  {
    double worst = std::fabs(fh) / lid_mass_;
    for (long i = 0; i < n_; ++i) worst = std::max({worst, std::fabs(fx_[i]), std::fabs(fy_[i])});
    return worst;
  }

  // the pair list, by a grid of cells at least 2 rmax + skin wide
  void build()
  {
    const double reach = (2.0 + SKIN) * rmax_;
    double ylo = y_[0], yhi = y_[0];
    for (long i = 0; i < n_; ++i) {
      ylo = std::min(ylo, y_[i]);
      yhi = std::max(yhi, y_[i]);
    }
    long ncx = std::max(1L, static_cast<long>(width_ / reach));
    if (periodic_ && ncx < 3) ncx = 1;    // else a row would see a column twice
    const long ncy = std::max(1L, static_cast<long>((yhi - ylo) / reach) + 1);
    const double cx = width_ / ncx;
    std::vector<long> head(ncx * ncy, -1), next(n_, -1);
    auto column = [&](double x) {
      long c = static_cast<long>(std::floor(x / cx));
      if (periodic_) return ((c % ncx) + ncx) % ncx;
      return std::min(std::max(c, 0L), ncx - 1);
    };
    auto row = [&](double y) {
      return std::min(std::max(static_cast<long>((y - ylo) / reach), 0L), ncy - 1);
    };
    for (long i = n_ - 1; i >= 0; --i) {
      const long c = column(x_[i]) * ncy + row(y_[i]);
      next[i] = head[c];
      head[c] = i;
    }
    pairs_.clear();
    const double reach2 = reach * reach;
    const long span = (ncx == 1) ? 0 : 1;
    for (long i = 0; i < n_; ++i) {
      const long ci = column(x_[i]), ri = row(y_[i]);
      for (long a = -span; a <= span; ++a) {
        long c = ci + a;
        if (periodic_) c = ((c % ncx) + ncx) % ncx;
        else if (c < 0 || c >= ncx) continue;
        for (long b = -1; b <= 1; ++b) {
          const long rr = ri + b;
          if (rr < 0 || rr >= ncy) continue;
          for (long j = head[c * ncy + rr]; j >= 0; j = next[j]) {
            if (j <= i) continue;
            const double ux = dx(x_[j], x_[i]), uy = y_[j] - y_[i];
            if (ux * ux + uy * uy < reach2) pairs_.push_back(Pair{i, j, r_[i] + r_[j]});
          }
        }
      }
      x0_[i] = x_[i];
      y0_[i] = y_[i];
    }
  }

  // forces of the overlaps (harmonic) and the walls; the lid's net force up
  double forces(double p)
  {
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    for (const Pair &pair : pairs_) {
      const long i = pair.i, j = pair.j;
      const double reach = pair.reach;
      const double ux = dx(x_[j], x_[i]), uy = y_[j] - y_[i];
      const double d2 = ux * ux + uy * uy;
      if (d2 >= reach * reach) continue;
      const double d = std::sqrt(d2);
      const double f = (reach - d) / d;
      fx_[i] -= f * ux;
      fy_[i] -= f * uy;
      fx_[j] += f * ux;
      fy_[j] += f * uy;
    }
    double lid = 0.0;
    for (long i = 0; i < n_; ++i) {
      const double r = r_[i];
      if (y_[i] < r) fy_[i] += r - y_[i];
      const double up = y_[i] + r - h_;
      if (up > 0.0) {
        fy_[i] -= up;
        lid += up;
      }
      if (!periodic_) {
        if (x_[i] < r) fx_[i] += r - x_[i];
        if (x_[i] > width_ - r) fx_[i] -= x_[i] - (width_ - r);
      }
    }
    return lid - p * width_;
  }
};

}    // namespace

/* ----------------------------------------------------------------------
   n disks of radius[i] at x[i], y[i] (overlapping or not) in a box of the
   width (walls at 0 and width, or periodic) between a floor at y = 0 and a
   lid at *height, minimised at the pressures[0..nstages) in turn, each from
   where the last ended, until every force is below ftol times the pressure;
   each stage's FIRE iterations into iterations (and to stage_done, if not
   null, as each stage ends); returns nstages, with the
   centres in x and y (x in [0, width) if periodic) and the lid's height in
   *height; or the index of the stage that failed, x, y and *height then
   unchanged (why then says what happened)
------------------------------------------------------------------------- */

extern "C" long gw_jam(double *x, double *y, const double *radius, long n, double width,
                       int periodic, double *height, const double *pressures, long nstages,
                       double ftol, long max_iterations, long *iterations,
                       void (*stage_done)(long stage, long iterations), char *why,
                       long why_len)
{
  Jam jam(x, y, radius, n, width, periodic != 0, *height);
  for (long s = 0; s < nstages; ++s) {
    iterations[s] = jam.minimise(pressures[s], ftol, max_iterations, why, why_len);
    if (iterations[s] < 0) return s;
    if (stage_done) stage_done(s, iterations[s]);
  }
  jam.centres(x, y);
  *height = jam.height();
  return nstages;
}
