#include "estimator/filter/pf_vs_exact.h"

#include "estimator/filter/sampling_error.h"

namespace cfid::filter {

PfVsExact compare_with_exact(const model::Model& m, const FilterParams& p,
                             const std::vector<Wrench>& wrenches,
                             const PfVsExactObserver& observe) {
  ParticleFilter pf(m, p);
  ExactFilter ex(m, p);
  double tv_sum = 0, floor_sum = 0;
  PfVsExact out;
  for (size_t k = 0; k < wrenches.size(); ++k) {
    pf.step(wrenches[k]);
    if (!ex.step(wrenches[k]).in_contact) continue;
    const double tv = 0.5 * (pf.cf_belief() - ex.cf_belief()).cwiseAbs().sum();
    tv_sum += tv;
    floor_sum += expected_sampling_tv(ex.cf_belief(), p.particles);
    ++out.in_contact;
    if (observe) observe(k, tv, pf, ex);
  }
  if (out.in_contact > 0) {
    out.mean_tv = tv_sum / out.in_contact;
    out.mean_floor = floor_sum / out.in_contact;
  }
  return out;
}

}  // namespace cfid::filter
