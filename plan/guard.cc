#include "plan/guard.h"

#include <Eigen/QR>

#include <cmath>
#include <limits>

#include "common/errors.h"

namespace cfid::plan {

namespace {

std::vector<double> row_major(const Eigen::MatrixXd& m) {
  std::vector<double> out(static_cast<size_t>(m.rows() * m.cols()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out[static_cast<size_t>(i * m.cols() + j)] = m(i, j);
  return out;
}

}  // namespace

GuardCone::GuardCone(const Eigen::MatrixXd& facets, const Eigen::MatrixXd& complement, int dim,
                     const std::string& where, const GuardUnits& units) {
  if (dim != 3 && dim != 6)
    throw InputError(where + ": guard dim " + std::to_string(dim) + " (must be 3 or 6)");
  if (!(std::isfinite(units.force) && units.force > 0 && std::isfinite(units.torque) && units.torque > 0))
    throw InputError(where + ": guard units " + std::to_string(units.force) + " N, " + std::to_string(units.torque) +
                     " N m (must be finite and > 0)");
  for (const auto& [m, what] : {std::pair<const Eigen::MatrixXd*, const char*>{&facets, "facets"},
                                {&complement, "complement"}}) {
    if (m->rows() > 0 && m->cols() != dim)
      throw InputError(where + ": guard " + what + " have " + std::to_string(m->cols()) +
                       " columns, the guard's dim is " + std::to_string(dim));
    if (!m->allFinite()) throw InputError(where + ": guard " + what + " hold NaN or infinite values");
  }
  if (complement.rows() > dim)
    throw InputError(where + ": guard complement has " + std::to_string(complement.rows()) +
                     " rows, more than the dim " + std::to_string(dim));
  dim_ = dim;
  // Coordinate j in units: w_j / unit_j. A row r of F (or E) acts on the scaled u as r S,
  // S = diag(unit): r w = (r S) u.
  Eigen::VectorXd unit(dim);
  if (dim == 3)
    unit << units.force, units.force, units.torque;
  else
    unit << units.force, units.force, units.force, units.torque, units.torque, units.torque;
  for (int j = 0; j < dim; ++j) inv_unit_[j] = 1 / unit[j];
  Eigen::MatrixXd f = facets.rows() > 0 ? Eigen::MatrixXd(facets * unit.asDiagonal()) : Eigen::MatrixXd(0, dim);
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    const double n = f.row(i).norm();
    if (!(n > 1e-12)) throw InputError(where + ": guard facet row " + std::to_string(i) + " is zero");
    f.row(i) /= n;
  }
  Eigen::MatrixXd e(0, dim);
  if (complement.rows() > 0) {
    // Orthonormal rows spanning the same space: the thin Q of (E S)^T.
    const Eigen::MatrixXd es = complement * unit.asDiagonal();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(es.transpose());
    const Eigen::MatrixXd r = qr.matrixQR().topRows(complement.rows()).triangularView<Eigen::Upper>();
    for (Eigen::Index i = 0; i < r.rows(); ++i)
      if (!(std::abs(r(i, i)) > 1e-6 * es.row(i).norm()))
        throw InputError(where + ": guard complement rows are linearly dependent");
    e = (qr.householderQ() * Eigen::MatrixXd::Identity(dim, complement.rows())).transpose();
  }
  n_facets_ = static_cast<int>(f.rows());
  n_complement_ = static_cast<int>(e.rows());
  facets_ = row_major(f);
  complement_ = row_major(e);
}

GuardCheck GuardCone::check(const double* w, double tolerance) const {
  if (dim_ == 0) throw InputError("guard check on an empty guard (no cone)");
  if (!std::isfinite(tolerance) || tolerance < 0)
    throw InputError("guard tolerance " + std::to_string(tolerance) + " (must be finite and >= 0)");
  for (int j = 0; j < dim_; ++j)
    if (!std::isfinite(w[j]))
      throw InputError("guard check: wrench component " + std::to_string(j) + " is NaN or infinite");
  double u[6];
  for (int j = 0; j < dim_; ++j) u[j] = w[j] * inv_unit_[j];
  GuardCheck c;
  double off2 = 0;
  for (int i = 0; i < n_complement_; ++i) {
    double d = 0;
    for (int j = 0; j < dim_; ++j) d += complement_[static_cast<size_t>(i * dim_ + j)] * u[j];
    off2 += d * d;
  }
  c.off_span = std::sqrt(off2);
  c.worst_facet = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_facets_; ++i) {
    double v = 0;
    for (int j = 0; j < dim_; ++j) v += facets_[static_cast<size_t>(i * dim_ + j)] * u[j];
    if (v > c.worst_facet) {
      c.worst_facet = v;
      c.worst_facet_index = i;
    }
  }
  const double violation = std::max(0.0, c.worst_facet);
  const double distance = std::sqrt(off2 + violation * violation);
  c.margin = distance > 0 ? tolerance - distance : tolerance - c.worst_facet;
  c.inside = c.margin >= 0;
  return c;
}

GuardCheck GuardCone::check(const Eigen::Ref<const Eigen::VectorXd>& w, double tolerance) const {
  if (w.size() != dim_)
    throw InputError("guard check: wrench of " + std::to_string(w.size()) + " components, the guard's dim is " +
                     std::to_string(dim_));
  double buf[6];
  for (int j = 0; j < dim_; ++j) buf[j] = w[j];
  return check(buf, tolerance);
}

void to_guard_coordinates(const Wrench& w, int dim, double out[6]) {
  if (dim == 6) {
    for (int j = 0; j < 6; ++j) out[j] = w[j];
  } else if (dim == 3) {
    out[0] = w[0];
    out[1] = w[1];
    out[2] = w[5];
  } else {
    throw InputError("guard dim " + std::to_string(dim) + " (must be 3 or 6)");
  }
}

PlanGuards::PlanGuards(const Plan& plan, const model::Model* model, const GuardUnits& units) {
  if (model) {
    if (!plan.model_hash.empty() && plan.model_hash != model->hash)
      throw InputError("plan is for model " + plan.model_hash + ", not " + model->hash);
    if (!plan.task.empty() && plan.task != model->task.name)
      throw InputError("plan is for task '" + plan.task + "', the model's is '" + model->task.name + "'");
  }
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& s = plan.steps[i];
    const std::string where = "step " + std::to_string(i) + " (" + s.cf + ")";
    StepGuard g;
    g.cf = s.cf;
    const bool inline_cone = s.guard.cf_index >= 0 && !s.guard.facets_in_model;
    if (model) {
      g.cf_index = model->find_cf(s.cf);
      if (g.cf_index < 0) throw InputError(where + ": no CF of that name in the model");
      if (s.guard.cf_index >= 0 && s.guard.cf_index != g.cf_index)
        throw InputError(where + ": guard cf_index " + std::to_string(s.guard.cf_index) +
                         " is not the step's CF (index " + std::to_string(g.cf_index) + " in the model)");
      if (s.guard.cf_index >= 0 && s.guard.dim != model->wrench_dim())
        throw InputError(where + ": guard dim " + std::to_string(s.guard.dim) + ", the model's wrench dimension is " +
                         std::to_string(model->wrench_dim()));
    }
    if (inline_cone) {
      g.cone = GuardCone(s.guard.facets, s.guard.complement, s.guard.dim, where, units);
    } else {
      if (!model)
        throw InputError(where + ": the guard is not in the plan file" +
                         std::string(s.guard.facets_in_model ? " (facets_in_model)" : "") +
                         ": the model " + (plan.model_hash.empty() ? std::string("of the plan") : plan.model_hash) +
                         " is needed");
      const model::WrenchCone& cone = model->cfs[static_cast<size_t>(g.cf_index)].resulting_cone;
      g.cone = GuardCone(cone.facets, cone.complement, model->wrench_dim(), where + " (the model's cone)", units);
      g.from_model = true;
    }
    if (dim_ == 0) dim_ = g.cone.dim();
    if (g.cone.dim() != dim_)
      throw InputError(where + ": guard dim " + std::to_string(g.cone.dim()) + ", the plan's first step has " +
                       std::to_string(dim_));
    steps_.push_back(std::move(g));
  }
}

const StepGuard& PlanGuards::step(int i) const {
  if (i < 0 || i >= n_steps())
    throw InputError("plan step " + std::to_string(i) + " out of range (the plan has " + std::to_string(n_steps()) +
                     " steps)");
  return steps_[static_cast<size_t>(i)];
}

GuardCheck PlanGuards::check(int i, const double* w, double tolerance) const {
  return step(i).cone.check(w, tolerance);
}

GuardCheck PlanGuards::check(int i, const Wrench& w, double tolerance) const {
  const StepGuard& g = step(i);
  double buf[6];
  to_guard_coordinates(w, g.cone.dim(), buf);
  return g.cone.check(buf, tolerance);
}

}  // namespace cfid::plan
