/* ----------------------------------------------------------------------
   granwave: C entry points to contact_law.h for Python (ctypes), so that
   curves, references and tests evaluate the very law the pair style uses,
   and the constants the plugin and the Python scenes share
------------------------------------------------------------------------- */

#include "contact_law.h"
#include "granwave_warnings.h"
#include "halfsine_pulse.h"

#include <iterator>

using GranWave::Branch;
using GranWave::ContactLaw;

#ifndef GRANWAVE_BUILD_ID
#error "GRANWAVE_BUILD_ID must be defined (CMakeLists.txt computes it from the sources)"
#endif

// name k of a list, or nullptr when k is out of range
template <std::size_t N> static const char *name_at(const char *const (&names)[N], int k)
{
  return (k >= 0 && k < static_cast<int>(N)) ? names[k] : nullptr;
}

extern "C" {

// material and options of one law, as the Python side passes them
struct gw_law {
  int model;       // index into gw_model_name()
  int pag_form;    // index into gw_pag_form_name()
  int pressure;    // index into gw_thornton_pressure_name()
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

// x^n as the branches take it (ContactLaw::power: a table for n = 1.35, branch_power.h)
void gw_branch_power(int n, const double *x, double y, double *out)
{
  for (int k = 0; k < n; k++) out[k] = ContactLaw::power(x[k], y);
}

/* ----------------------------------------------------------------------
   names of models and options, in the order of their indices in gw_law
   (contact_law.h, the lists pair gran/ep parses); nullptr out of range
------------------------------------------------------------------------- */

int gw_model_count(void) { return static_cast<int>(std::size(GranWave::MODEL_NAMES)); }
const char *gw_model_name(int k) { return name_at(GranWave::MODEL_NAMES, k); }

int gw_pag_form_count(void) { return static_cast<int>(std::size(GranWave::PAG_FORM_NAMES)); }
const char *gw_pag_form_name(int k) { return name_at(GranWave::PAG_FORM_NAMES, k); }

int gw_thornton_pressure_count(void)
{
  return static_cast<int>(std::size(GranWave::THORNTON_PRESSURE_NAMES));
}
const char *gw_thornton_pressure_name(int k)
{
  return name_at(GranWave::THORNTON_PRESSURE_NAMES, k);
}

/* ----------------------------------------------------------------------
   shared constants: E* of two materials, the pulse's fewest steps
------------------------------------------------------------------------- */

double gw_effective_modulus(double e1, double nu1, double e2, double nu2)
{
  return GranWave::effective_modulus(e1, nu1, e2, nu2);
}

double gw_min_pulse_steps(void) { return GranWave::MIN_PULSE_STEPS; }

// the plugin's warnings Python recognises: names, and the text each message starts with
int gw_warning_count(void) { return static_cast<int>(std::size(GranWave::WARNING_NAMES)); }
const char *gw_warning_name(int k) { return name_at(GranWave::WARNING_NAMES, k); }
const char *gw_warning_text(int k) { return name_at(GranWave::WARNING_TEXTS, k); }

/* ----------------------------------------------------------------------
   identity of this build: SHA-256 over the plugin's sources (CMakeLists.txt),
   equal for equal sources and LAMMPS version
------------------------------------------------------------------------- */

const char *gw_build_id(void) { return GRANWAVE_BUILD_ID; }
}
