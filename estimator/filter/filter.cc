#include "estimator/filter/filter.h"

#include <cstdio>

#include "estimator/filter/block_filter.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/particle_filter.h"

namespace cfid::filter {

namespace {

std::string mib(size_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

}  // namespace

std::string MemoryReport::describe() const {
  return "filter memory: " + mib(total) + " (" + std::to_string(total) + " bytes: state tables " +
         mib(state_tables) + ", workspace " + mib(workspace) + ") of a budget of " + mib(budget);
}

MemoryReport memory_report(const model::Model& model, const FilterParams& params) {
  const StateSpace space(model, params);  // the block filter's own state is a few bytes
  return resolve_engine(params.engine, model.task.dim) == Engine::kExact
             ? ExactFilter::memory_for(space, params)
                                         : ParticleFilter::memory_for(space, params);
}

size_t required_bytes(const model::Model& model, const FilterParams& params) {
  return memory_report(model, params).total;
}

InputProblem input_problem(const Wrench& z, const FilterParams& params) {
  if (!z.allFinite()) return InputProblem::kNotFinite;
  // Finite components can still overflow the norm: compare the largest first.
  const double f_max = z.head<3>().cwiseAbs().maxCoeff(), t_max = z.tail<3>().cwiseAbs().maxCoeff();
  if (f_max > params.max_force || t_max > params.max_torque) return InputProblem::kImplausible;
  if (z.head<3>().norm() > params.max_force || z.tail<3>().norm() > params.max_torque)
    return InputProblem::kImplausible;
  return InputProblem::kNone;
}

namespace {

std::unique_ptr<Filter> make_engine(const model::Model& model, const FilterParams& params) {
  if (resolve_engine(params.engine, model.task.dim) == Engine::kExact)
    return std::make_unique<ExactFilter>(model, params, params.exact_prune);
  return std::make_unique<ParticleFilter>(model, params);
}

// The engine's params for blocks of n samples: the block's rate.
FilterParams block_params(const FilterParams& params, int n) {
  FilterParams p = params;
  const double rate = params.sample_rate_hz > 0 ? params.sample_rate_hz : kReferenceRateHz;
  p.sample_rate_hz = rate / n;
  p.decimate = 1;
  return p;
}

}  // namespace

std::unique_ptr<Filter> make_filter(const model::Model& model, const FilterParams& params) {
  validate(params);  // decimate too: the engine's StateSpace sees only the block's params
  const int n = resolve_decimate(params, model.task.dim);
  if (n <= 1) return make_engine(model, params);
  return std::make_unique<BlockFilter>(make_engine(model, block_params(params, n)), n);
}

}  // namespace cfid::filter
