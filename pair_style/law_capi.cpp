/* ----------------------------------------------------------------------
   granwave: C entry points to contact_law.h for Python (ctypes), so that
   curves, references and tests evaluate the very law the pair style uses
------------------------------------------------------------------------- */

#include "contact_law.h"

using GranWave::Branch;
using GranWave::ContactLaw;

extern "C" {

// material and options of one law, as the Python side passes them
struct gw_law {
  int model;       // 0 pag, 1 thornton, 2 hertz
  int pag_form;    // 0 printed, 1 continuous
  int pressure;    // 0 p_y, 1 sigma_y (thornton)
  double estar;
  double sigma_y;
};

// unloading branch: alpha_max, f_max, alpha_r, n
struct gw_branch {
  double alpha_max, f_max, alpha_r, n;
};

static ContactLaw make(const gw_law *p)
{
  return ContactLaw(static_cast<GranWave::Model>(p->model), p->estar, p->sigma_y,
                    static_cast<GranWave::PagForm>(p->pag_form),
                    static_cast<GranWave::ThorntonPressure>(p->pressure));
}

double gw_alpha_y(const gw_law *p, double rstar) { return make(p).alpha_y(rstar); }
double gw_force_y(const gw_law *p, double rstar) { return make(p).force_y(rstar); }
double gw_area_switch(const gw_law *p) { return make(p).area_switch(); }

void gw_loading_force(const gw_law *p, double rstar, int n, const double *alpha, double *out)
{
  const ContactLaw law = make(p);
  for (int k = 0; k < n; k++) out[k] = alpha[k] > 0.0 ? law.loading_force(rstar, alpha[k]) : 0.0;
}

void gw_branch_of(const gw_law *p, double rstar, double alpha_max, gw_branch *out)
{
  const Branch b = make(p).branch(rstar, alpha_max);
  out->alpha_max = b.alpha_max;
  out->f_max = b.f_max;
  out->alpha_r = b.alpha_r;
  out->n = b.n;
}

// force and elastic energy on the state (alpha, alpha_max) without memory update
void gw_force_state(const gw_law *p, double rstar, int n, const double *alpha,
                    const double *alpha_max, double *force, double *energy)
{
  const ContactLaw law = make(p);
  for (int k = 0; k < n; k++) {
    const double a = alpha[k];
    if (a <= 0.0) {
      force[k] = energy[k] = 0.0;
      continue;
    }
    const Branch b = law.branch(rstar, a > alpha_max[k] ? a : alpha_max[k]);
    force[k] = ContactLaw::branch_force(b, a);
    energy[k] = ContactLaw::branch_energy(b, a);
  }
}

double gw_loading_work(const gw_law *p, double rstar, double alpha_a, double alpha_b)
{
  return make(p).loading_work(rstar, alpha_a, alpha_b);
}

void gw_dissipation(const gw_law *p, double rstar, int n, const double *alpha_max, double *out)
{
  const ContactLaw law = make(p);
  for (int k = 0; k < n; k++)
    out[k] = alpha_max[k] > 0.0 ? law.dissipation(rstar, alpha_max[k]) : 0.0;
}
}
