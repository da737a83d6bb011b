/* ----------------------------------------------------------------------
   granwave: a C entry point for granwave.packing.deposit (ctypes): disks
   deposited one by one, each falling along -y from its drop x and rolling
   without friction on what it meets until two contacts, the floor or a
   side wall hold it against gravity (sequential deposition, Visscher and
   Bolsterli's rule); LAMMPS-free
------------------------------------------------------------------------- */

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace {

constexpr double EPS_ANGLE = 1e-12;     // a roll's start is not an event
// nor, for a contact it starts on, the first 1e-6 rad (where that contact's angle is
// ill-conditioned: two circles meeting at a tangent)
constexpr double EPS_TOUCHING = 1e-6;
constexpr double TOUCH_TOL = 1e-9;      // touching: a gap below this share of the distance
constexpr double OVERLAP_TOL = 1e-9;    // placed disks may overlap by this share of r_i + r_j
constexpr long MAX_MOVES = 100000;      // falls and rolls of one disk before giving up

struct Vec {
  double x, y;
};

double cross(Vec a, Vec b) { return a.x * b.y - a.y * b.x; }

// up = la a + mu b with la, mu >= 0: two contacts of normals a and b hold a disk up
bool holds(Vec a, Vec b)
{
  const double det = cross(a, b);
  if (det == 0.0) return false;
  return -b.x / det >= 0.0 && a.x / det >= 0.0;
}

/* ----------------------------------------------------------------------
   the deposit: placed disks in a grid of cells at least 2 rmax wide
------------------------------------------------------------------------- */

class Deposit {
 public:
  Deposit(const double *radius, long n, double width, bool periodic) :
      r_(radius), width_(width), periodic_(periodic), x_(n), y_(n)
  {
    rmax_ = 0.0;
    for (long i = 0; i < n; ++i) rmax_ = std::fmax(rmax_, radius[i]);
    ncx_ = std::max(1L, static_cast<long>(width / (2.0 * rmax_)));
    cell_ = width / ncx_;
    cells_.resize(ncx_);
    top_.assign(ncx_, -1);
  }

  double x(long i) const { return x_[i]; }
  double y(long i) const { return y_[i]; }

  // place disk i dropped at x0; false (with why) if it cannot be placed cleanly
  bool place(long i, double x0, char *why, long why_len)
  {
    Vec p{x0, std::numeric_limits<double>::infinity()};
    long on = fall(i, p, -1);    // -1: the floor
    int wall = 0;                    // -1 / +1: touching the left / right wall while falling
    for (long move = 0; move < MAX_MOVES; ++move) {
      if (on < 0) return settle(i, p, why, why_len);    // the floor holds any disk
      if (wall != 0) {                                  // landed on `on` beside a wall
        if (holds(normal(p, on), Vec{-1.0 * wall, 0.0})) return settle(i, p, why, why_len);
        wall = 0;
      }
      long hit = -1;
      int hit_wall = 0;
      const bool ended = roll(i, p, on, hit, hit_wall);
      if (!ended) {                         // over the equator of `on`: falls again
        on = fall(i, p, on);
        continue;
      }
      if (hit_wall != 0) {                  // against a side wall, on `on`
        if (holds(normal(p, on), Vec{-1.0 * hit_wall, 0.0})) return settle(i, p, why, why_len);
        wall = hit_wall;                    // slides down the wall
        on = fall(i, p, on);
        continue;
      }
      if (hit < 0) return settle(i, p, why, why_len);    // on the floor
      const Vec a = normal(p, on), b = normal(p, hit);
      if (holds(a, b)) return settle(i, p, why, why_len);
      // rolls on the disk it met if that moves it away from the other, else it is wedged
      const Vec t = downhill(b);
      if (t.x * a.x + t.y * a.y < 0.0) return settle(i, p, why, why_len);
      on = hit;
    }
    std::snprintf(why, why_len, "disk %ld found no rest in %ld moves", i + 1, MAX_MOVES);
    return false;
  }

 private:
  const double *r_;
  double width_;
  bool periodic_;
  double rmax_ = 0.0, cell_ = 0.0;
  long ncx_ = 1;
  std::vector<double> x_, y_;
  std::vector<std::vector<std::vector<long>>> cells_;    // [column][row] -> disks
  std::vector<long> top_;                                // highest occupied row of a column

  double dx(double a, double b) const
  {
    double d = a - b;
    if (periodic_) d -= width_ * std::nearbyint(d / width_);
    return d;
  }

  long wrap(long c) const { return ((c % ncx_) + ncx_) % ncx_; }

  long column(double x) const
  {
    long c = static_cast<long>(std::floor(x / cell_));
    if (periodic_) return wrap(c);
    return std::min(std::max(c, 0L), ncx_ - 1);
  }

  // the distinct columns within `reach` columns of x
  std::vector<long> columns(double x, long reach) const
  {
    std::vector<long> out;
    const long c = column(x);
    for (long k = -reach; k <= reach; ++k) {
      long cc = c + k;
      if (periodic_) cc = wrap(cc);
      else if (cc < 0 || cc >= ncx_) continue;
      bool seen = false;
      for (long o : out) seen = seen || (o == cc);
      if (!seen) out.push_back(cc);
    }
    return out;
  }

  // visit(m) for every placed disk m in the cells within `reach` columns and rows of (x, y)
  template <class Visit> void near(double x, double y, long reach, Visit &&visit) const
  {
    const long row0 = static_cast<long>(y / cell_);
    for (long c : columns(x, reach)) {
      const auto &rows = cells_[c];
      for (long row = std::max(0L, row0 - reach); row <= row0 + reach; ++row) {
        if (row >= static_cast<long>(rows.size())) break;
        for (long m : rows[row]) visit(m);
      }
    }
  }

  // unit normal of disk on's contact at p (from on's centre to p)
  Vec normal(Vec p, long on) const
  {
    const Vec d{dx(p.x, x_[on]), p.y - y_[on]};
    const double len = std::hypot(d.x, d.y);
    return Vec{d.x / len, d.y / len};
  }

  // the way down along a contact of normal n (perpendicular to n, y falling)
  static Vec downhill(Vec n)
  {
    Vec t{n.y, -n.x};
    if (t.y > 0.0 || (t.y == 0.0 && t.x < 0.0)) t = Vec{-t.x, -t.y};
    return t;
  }

  /* --------------------------------------------------------------------
     fall along -y from p: the disk it lands on (p moved there), or -1 and
     p on the floor; skip is the disk it leaves
  ----------------------------------------------------------------------- */

  long fall(long i, Vec &p, long skip) const
  {
    const double r = r_[i];
    double best = r;    // the floor
    long on = -1;
    for (long c : columns(p.x, 1)) {
      const auto &rows = cells_[c];
      long row = top_[c];
      if (std::isfinite(p.y)) row = std::min(row, static_cast<long>(p.y / cell_) + 2);
      for (; row >= 0; --row) {
        if ((row + 1) * cell_ + 2.0 * rmax_ <= best) break;    // nothing below lands higher
        if (row >= static_cast<long>(rows.size())) continue;
        for (long m : rows[row]) {
          if (m == skip) continue;
          const double d = r + r_[m];
          const double h = dx(p.x, x_[m]);
          if (std::fabs(h) >= d) continue;
          const double land = y_[m] + std::sqrt(d * d - h * h);
          // touching it already counts (rounding may put land an ulp above p.y)
          if (land > best && land <= p.y + TOUCH_TOL * d) {
            best = land;
            on = m;
          }
        }
      }
    }
    p.y = best;
    return on;
  }

  /* --------------------------------------------------------------------
     roll downhill on disk `on` from p: true if it met a disk (hit), the
     floor (hit -1) or a wall (hit_wall) before on's equator; p moved there
  ----------------------------------------------------------------------- */

  bool roll(long i, Vec &p, long on, long &hit, int &hit_wall) const
  {
    const double r = r_[i];
    const double d = r + r_[on];
    const double xo = x_[on], yo = y_[on];
    const double theta0 = std::atan2(p.y - yo, dx(p.x, xo));
    if (std::sin(theta0) <= 0.0) return false;    // at or below the equator: falls off
    const double dir = (std::cos(theta0) >= 0.0) ? -1.0 : 1.0;    // right side: towards 0
    const double span = (dir < 0.0) ? theta0 : M_PI - theta0;
    const Vec start{-dir * std::sin(theta0), dir * std::cos(theta0)};    // its first motion
    double first = span;
    hit = -2;
    hit_wall = 0;
    auto consider = [&](double psi, long what, int wall, bool touching) {
      double phi = std::remainder(dir * (psi - theta0), 2.0 * M_PI);
      if (phi <= (touching ? EPS_TOUCHING : EPS_ANGLE) || phi > first) return;
      first = phi;
      hit = what;
      hit_wall = wall;
    };
    auto at_once = [&](long what, int wall) {    // touching it already, and moving into it
      first = 0.0;
      hit = what;
      hit_wall = wall;
    };
    // other disks: where the circle of radius d about `on` meets that of r + r_m about m
    near(xo, yo, 2, [&](long m) {
      if (m == on) return;
      const double dm = r + r_[m];
      const double ux = dx(x_[m], xo), uy = y_[m] - yo;
      const double sep = std::hypot(ux, uy);
      if (sep >= d + dm || sep <= std::fabs(d - dm)) return;
      const double base = std::atan2(uy, ux);
      const double half = std::acos((d * d + sep * sep - dm * dm) / (2.0 * d * sep));
      const Vec away{dx(p.x, x_[m]), p.y - y_[m]};
      const bool touching = std::hypot(away.x, away.y) < dm * (1.0 + TOUCH_TOL);
      if (touching && start.x * away.x + start.y * away.y < 0.0) {
        at_once(m, 0);
        return;
      }
      consider(base + half, m, 0, touching);
      consider(base - half, m, 0, touching);
    });
    // the floor (a small disk on it under a larger one) and the side walls
    if (yo < r) {
      const double s = (r - yo) / d;
      consider(std::asin(s), -1, 0, false);
      consider(M_PI - std::asin(s), -1, 0, false);
    }
    if (!periodic_) {
      for (int wall : {-1, 1}) {
        const double at = (wall < 0) ? r : width_ - r;
        const double c = (at - xo) / d;
        if (std::fabs(c) >= 1.0) continue;
        const bool touching = std::fabs(p.x - at) < TOUCH_TOL * d;
        if (touching && start.x * wall > 0.0) {
          at_once(-2, wall);
          continue;
        }
        consider(std::acos(c), -2, wall, touching);
        consider(-std::acos(c), -2, wall, touching);
      }
    }
    const double theta = theta0 + dir * first;
    p = Vec{xo + d * std::cos(theta), yo + d * std::sin(theta)};
    if (periodic_) p.x -= width_ * std::floor(p.x / width_);
    return hit_wall != 0 || hit != -2;    // else it reached the equator
  }

  // keep disk i at p, unless it overlaps a placed disk (then why says so)
  bool settle(long i, Vec p, char *why, long why_len)
  {
    const double r = r_[i];
    long overlapped = -1;
    double by = 0.0;
    near(p.x, p.y, 1, [&](long m) {
      const double d = r + r_[m];
      const double gap = std::hypot(dx(p.x, x_[m]), p.y - y_[m]) - d;
      if (overlapped < 0 && gap < -OVERLAP_TOL * d) {
        overlapped = m;
        by = -gap / d;
      }
    });
    if (overlapped >= 0) {
      std::snprintf(why, why_len, "disk %ld came to rest overlapping disk %ld by %.3g of "
                    "their radii", i + 1, overlapped + 1, by);
      return false;
    }
    x_[i] = p.x;
    y_[i] = p.y;
    const long c = column(p.x);
    const long row = static_cast<long>(p.y / cell_);
    if (row >= static_cast<long>(cells_[c].size())) cells_[c].resize(row + 1);
    cells_[c][row].push_back(i);
    top_[c] = std::max(top_[c], row);
    return true;
  }
};

}    // namespace

/* ----------------------------------------------------------------------
   n disks of radius[i], dropped in order at x = drop[i] into a box of the
   width (walls at 0 and width, or periodic, then wider than 8 radii: a
   rolling disk sees one image of each other) onto a floor at y = 0: their
   centres into x and y; returns n, or the index of the disk that failed
   (why then says what happened)
------------------------------------------------------------------------- */

extern "C" long gw_deposit(const double *radius, const double *drop, long n, double width,
                           int periodic, double *x, double *y, char *why, long why_len)
{
  Deposit deposit(radius, n, width, periodic != 0);
  for (long i = 0; i < n; ++i) {
    if (!deposit.place(i, drop[i], why, why_len)) return i;
    x[i] = deposit.x(i);
    y[i] = deposit.y(i);
  }
  return n;
}
