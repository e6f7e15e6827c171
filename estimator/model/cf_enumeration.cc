#include "estimator/model/cf_enumeration.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <random>

#include "common/demand.h"
#include "common/errors.h"
#include "estimator/model/contact_name.h"
#include "estimator/model/pose.h"

namespace cfid::model {

namespace {

constexpr int kMaxPoolPerCf = 400;  // valid poses kept per CF before the spread selection
constexpr size_t kMaxLeads = 20000;  // chance touches of other CFs kept for building

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Random poses realising sets of contacts. Its numbers come from std::mt19937_64 through
// std:: distributions, not common/rng.h: every enumerated pose, and so every bundled model
// file and its hash, is made of this stream (a std:: distribution may draw differently on
// another standard library; the model hash then tells).
class Sampler {
 public:
  Sampler(const TaskGeometry& g, uint64_t seed) : g_(g), a_(g.a()), b_(g.b()), dim_(g.task().dim), rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double normal() { return std::normal_distribution<double>(0, 1)(rng_); }
  size_t index(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  Eigen::Matrix3d random_rotation() {
    const Task& t = g_.task();
    if (dim_ == 2) return Eigen::AngleAxisd(uniform(t.theta.lo, t.theta.hi), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return rotation_from_rpy(uniform(t.roll.lo, t.roll.hi), uniform(t.pitch.lo, t.pitch.hi), uniform(t.yaw.lo, t.yaw.hi));
  }

  Eigen::Matrix3d perturbed(const Eigen::Matrix3d& r, double sigma) {
    if (dim_ == 2) return Eigen::AngleAxisd(sigma * normal(), Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
    return exp_so3(sigma * Eigen::Vector3d(normal(), normal(), normal())) * r;
  }

  // A random point on element `id` of body g (body frame).
  Eigen::Vector3d random_point(const BodyGeometry& g, int id) {
    const Element& e = g.elements[id];
    if (e.dim == 0) return g.vertices[e.vertices[0]];
    if (e.dim == 1) {
      const double s = uniform(0, 1);
      return (1 - s) * g.vertices[e.vertices[0]] + s * g.vertices[e.vertices[1]];
    }
    // Face: a random convex combination biased to one vertex spreads over the loop.
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double wsum = 0;
    for (int i : e.vertices) {
      const double w = std::pow(uniform(0, 1), 3);
      p += w * g.vertices[i];
      wsum += w;
    }
    return wsum > 0 ? Eigen::Vector3d(p / wsum) : g.vertices[e.vertices[0]];
  }

  // Projects R onto the rotation constraints of `contacts`; false when it does not converge.
  bool project_rotation(const std::vector<ContactPair>& contacts, Eigen::Matrix3d& r) {
    for (int iter = 0; iter < 40; ++iter) {
      std::vector<double> res;
      std::vector<Eigen::Vector3d> jac;
      for (const auto& c : contacts) {
        const Element& be = b_.elements[c.b];
        const Element& ae = a_.elements[c.a];
        if (dim_ == 2) {
          if (be.dim == 1 && ae.dim == 1) {
            const Eigen::Vector3d rn = r * be.normal;
            const Eigen::Vector3d d = Eigen::Vector3d::UnitZ().cross(rn);
            res.push_back(rn.x() + ae.normal.x());
            jac.emplace_back(0, 0, d.x());
            res.push_back(rn.y() + ae.normal.y());
            jac.emplace_back(0, 0, d.y());
          }
          continue;
        }
        if (be.dim == 2 && ae.dim == 2) {
          const Eigen::Vector3d rn = r * be.normal;
          const Eigen::Matrix3d j = -skew(rn);
          for (int k = 0; k < 3; ++k) {
            res.push_back(rn[k] + ae.normal[k]);
            jac.push_back(j.row(k).transpose());
          }
        } else if (be.dim == 1 && ae.dim == 2) {
          const Eigen::Vector3d rd = r * be.direction;
          res.push_back(rd.dot(ae.normal));
          jac.push_back(rd.cross(ae.normal));
        } else if (be.dim == 2 && ae.dim == 1) {
          const Eigen::Vector3d rn = r * be.normal;
          res.push_back(rn.dot(ae.direction));
          jac.push_back(rn.cross(ae.direction));
        }
      }
      if (res.empty()) return true;
      Eigen::VectorXd rv(res.size());
      Eigen::MatrixXd jm(res.size(), 3);
      for (size_t k = 0; k < res.size(); ++k) {
        rv[k] = res[k];
        jm.row(k) = jac[k].transpose();
      }
      if (rv.norm() < 1e-11) return true;
      if (dim_ == 2) {
        const Eigen::VectorXd jz = jm.col(2);
        const double step = -jz.dot(rv) / std::max(jz.squaredNorm(), 1e-12);
        r = Eigen::AngleAxisd(step, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
      } else {
        const Eigen::Matrix3d h = jm.transpose() * jm + 1e-9 * Eigen::Matrix3d::Identity();
        const Eigen::Vector3d w = -h.ldlt().solve(jm.transpose() * rv);
        r = exp_so3(w) * r;
      }
    }
    return false;
  }

  // Samples one pose realising `contacts` from the start rotation r0.
  bool sample(const std::vector<ContactPair>& contacts, const Eigen::Matrix3d& r0, Pose& out,
              const Eigen::Vector3d* translation_hint = nullptr) {
    Eigen::Matrix3d r = r0;
    if (!project_rotation(contacts, r)) return false;
    const int n = dim_ == 2 ? 2 : 3;
    Eigen::MatrixXd c(contacts.size(), n);
    Eigen::VectorXd rhs(contacts.size());
    Eigen::VectorXd target = Eigen::VectorXd::Zero(n);
    for (size_t k = 0; k < contacts.size(); ++k) {
      const Element& be = b_.elements[contacts[k].b];
      const Element& ae = a_.elements[contacts[k].a];
      const Eigen::Vector3d pb = r * random_point(b_, contacts[k].b);
      const Eigen::Vector3d qa = random_point(a_, contacts[k].a);
      target += (qa - pb).head(n);
      const Eigen::Vector3d b0 = r * b_.vertices[be.vertices[0]];
      const Eigen::Vector3d a0 = a_.vertices[ae.vertices[0]];
      Eigen::Vector3d row;
      double value;
      if (ae.dim == a_.top_dim()) {  // B's element on A's face (dim 2: edge) plane
        row = ae.normal;
        value = ae.offset - ae.normal.dot(b0);
      } else if (be.dim == b_.top_dim()) {  // A's element on B's face (edge) plane
        row = r * be.normal;
        value = row.dot(a0) - be.offset;
      } else {  // dim 3 edge/edge: the two lines meet
        Eigen::Vector3d m = (r * be.direction).cross(ae.direction);
        if (m.norm() < 1e-6) return false;
        m.normalize();
        row = m;
        value = m.dot(a0 - b0);
      }
      c.row(k) = row.head(n).transpose();
      rhs[k] = value;
    }
    target /= static_cast<double>(contacts.size());
    // Most samples aim the free directions at a random point of the pose limits instead
    // (small limits next to large elements, a peg over a hole, are rarely hit otherwise).
    if (translation_hint) {
      // A walk from a known pose: stay near its translation.
      const double sigma = uniform(0, 1) < 0.5 ? 4 * g_.tolerance() : 0.05 * b_.size;
      for (int k = 0; k < n; ++k) target[k] = (*translation_hint)[k] + sigma * normal();
    } else if (uniform(0, 1) < 0.7) {
      const Task& task = g_.task();
      target[0] = uniform(task.x.lo, task.x.hi);
      target[1] = uniform(task.y.lo, task.y.hi);
      if (n == 3) target[2] = uniform(task.z.lo, task.z.hi);
    }
    // The translation nearest to the targets on the affine set {c t = rhs}.
    const Eigen::VectorXd fix = c.completeOrthogonalDecomposition().solve(rhs - c * target);
    const Eigen::VectorXd t = target + fix;
    if ((c * t - rhs).norm() > 1e-9) return false;
    Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
    tf.linear() = r;
    tf.translation().head(n) = t;
    out = make_pose(tf, dim_);
    return true;
  }

 private:
  const TaskGeometry& g_;
  const BodyGeometry& a_;
  const BodyGeometry& b_;
  int dim_;
  std::mt19937_64 rng_;
};

// Starts a sample from a random pose of `pool` (rotation and translation perturbed), or
// from a random rotation when the pool is empty.
bool walk(Sampler& sampler, const std::vector<Pose>& pool, int dim, double sigma_rotation,
          const std::vector<ContactPair>& contacts, Pose& out) {
  if (pool.empty()) return sampler.sample(contacts, sampler.random_rotation(), out);
  const Eigen::Isometry3d tf = pose_transform(pool[sampler.index(pool.size())], dim);
  const Eigen::Vector3d t = tf.translation();
  return sampler.sample(contacts, sampler.perturbed(tf.linear(), sigma_rotation), out, &t);
}

struct Found {
  std::vector<std::string> contacts;
  std::vector<ContactPair> pairs;
  std::vector<Pose> pool;
};

}  // namespace

double pose_distance(const Pose& p, const Pose& q, int dim, double length) {
  if (dim == 2) {
    const double dth = std::remainder(p[2] - q[2], 2 * M_PI);
    return (p.head<2>() - q.head<2>()).norm() + length * std::abs(dth);
  }
  const Eigen::Quaterniond a(p[3], p[4], p[5], p[6]), b(q[3], q[4], q[5], q[6]);
  return (p.head<3>() - q.head<3>()).norm() + length * a.angularDistance(b);
}

std::set<std::pair<int, int>> expand_contacts(const TaskGeometry& g, const std::vector<std::string>& contacts) {
  std::set<std::pair<int, int>> out;
  for (const auto& name : contacts) {
    ContactPair c;
    if (!g.resolve_contact(name, c)) throw InputError("contact '" + name + "': names no principal contact of the task");
    const BodyGeometry& a = g.a();
    const BodyGeometry& b = g.b();
    std::vector<int> xs{c.b}, ys{c.a};
    xs.insert(xs.end(), b.elements[c.b].sub.begin(), b.elements[c.b].sub.end());
    for (int y : a.elements[c.a].sub)
      if (a.named(y)) ys.push_back(y);
    for (int x : xs)
      for (int y : ys)
        if (!(b.elements[x].dim == 0 && a.elements[y].dim == 0)) out.insert({x, y});
  }
  return out;
}

bool cf_neighbours(const TaskGeometry& g, const std::vector<std::string>& cf_a, const std::vector<std::string>& cf_b) {
  // The paper's rule (CF_i ⊂ CF_j) on plain name sets misses real one-step transitions: a
  // vertex sliding into a flush edge, B.v0/A.e3 -> B.e3/A.e3, shares no name with its
  // successor, yet the flush contact contains the vertex contact. So the rule is applied to
  // principal contacts expanded into the sub-contacts they contain. Both sides are expanded
  // together (x' of x with y' of y): expanding one side at a time is not transitive when A's
  // face has convex edges (B.e2_3/A.f6 then holds B.e2_3/A.e8_11, which B.f0/A.f6 would not),
  // and the physics demonstrations' B.e2_3/A.f6 -> B.f0/A.f6 would not be an edge.
  const auto ea = expand_contacts(g, cf_a);
  const auto eb = expand_contacts(g, cf_b);
  if (ea == eb) return false;
  if (ea.size() < eb.size()) return std::includes(eb.begin(), eb.end(), ea.begin(), ea.end());
  if (eb.size() < ea.size()) return std::includes(ea.begin(), ea.end(), eb.begin(), eb.end());
  return false;
}

std::vector<std::pair<int, int>> cf_graph_edges(const TaskGeometry& g, const std::vector<std::vector<std::string>>& cfs) {
  std::vector<std::set<std::pair<int, int>>> expanded;
  for (const auto& cf : cfs) expanded.push_back(expand_contacts(g, cf));
  std::vector<std::pair<int, int>> edges;
  for (size_t i = 0; i < cfs.size(); ++i)
    for (size_t j = i + 1; j < cfs.size(); ++j) {
      const auto &a = expanded[i], &b = expanded[j];
      const bool sub = (a.size() < b.size() && std::includes(b.begin(), b.end(), a.begin(), a.end())) ||
                       (b.size() < a.size() && std::includes(a.begin(), a.end(), b.begin(), b.end()));
      if (sub) edges.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  return edges;
}

CfGraph enumerate_contact_formations(const Task& task, const EnumerationParams& params, EnumerationStatus* status) {
  const TaskGeometry geometry(task);
  return enumerate_contact_formations(geometry, params, status);
}

namespace {

// The search for CFs: poses sampled for sets of principal contacts, each kept when it
// classifies into exactly the contacts it was built for. Starts from single contacts, follows
// the CFs touched by chance (leads), and grows breadth-first from every CF found.
class CfSearch {
 public:
  CfSearch(const TaskGeometry& g, const EnumerationParams& params, EnumerationStatus& st)
      : g_(g),
        dim_(g.task().dim),
        tries_(params.search_samples > 0 ? params.search_samples : (dim_ == 2 ? 24 : 12)),
        sampler_(g, params.seed),
        st_(st) {}

  std::vector<Found>& found() { return found_; }
  Sampler& sampler() { return sampler_; }
  Pose& pose() { return pose_; }

  // A sampled pose counts only when it classifies exactly into the contacts it was built
  // for: a CF that exists only inside the tolerance band (an edge flush within 0.5 mm while
  // a vertex next to it is not) is not a CF a demonstration can hold.
  void record(const Pose& pose, const std::vector<ContactPair>& built) {
    ++st_.attempts;
    if (!g_.in_limits(pose)) return;
    const auto pairs = g_.classify_pairs(pose);
    if (pairs.empty()) return;
    bool same = pairs.size() == built.size();
    for (const auto& p : pairs)
      same = same && std::any_of(built.begin(), built.end(), [&](const ContactPair& c) { return c.name == p.name; });
    if (!same) {
      // Another CF touched by chance: a lead, to be built on purpose from this pose.
      if (leads_.size() < kMaxLeads && !index_of_.count(cf_name(g_.classify(pose))) && !g_.penetrates(pose))
        leads_.push_back({pairs, pose});
      return;
    }
    if (g_.penetrates(pose)) return;
    ++st_.valid_poses;
    std::vector<std::string> names;
    for (const auto& p : pairs) names.push_back(p.name);
    const std::string name = cf_name(names);
    auto it = index_of_.find(name);
    if (it == index_of_.end()) {
      it = index_of_.emplace(name, static_cast<int>(found_.size())).first;
      found_.push_back({names, pairs, {}});
      for (const auto& n : names) seen_contacts_.insert(n);
    }
    auto& pool = found_[it->second].pool;
    if (static_cast<int>(pool.size()) < kMaxPoolPerCf) pool.push_back(pose);
  }

  // Each single contact from random rotations.
  void sample_singles(const std::vector<ContactPair>& singles) {
    for (const auto& s : singles)
      for (int k = 0; k < 4 * tries_; ++k)
        if (sampler_.sample({s}, sampler_.random_rotation(), pose_)) record(pose_, {s});
  }

  // Leads: build each chance CF on purpose from where it was touched (a CF that exists only
  // inside the tolerance band fails here).
  void follow_leads() {
    for (; next_lead_ < leads_.size(); ++next_lead_) {
      const auto lead = leads_[next_lead_];
      std::vector<std::string> names;
      for (const auto& p : lead.first) names.push_back(p.name);
      if (index_of_.count(cf_name(names))) continue;
      const std::vector<Pose> from{lead.second};
      for (int k = 0; k < tries_; ++k)
        if (walk(sampler_, from, dim_, k % 2 ? 0.01 : 0.05, lead.first, pose_)) record(pose_, lead.first);
    }
  }

  // One breadth-first step from CF i: add each contact seen so far, and drop each of its
  // contacts in turn (a CF seen only with a neighbour, the peg flat on the hole's bottom only
  // while touching a wall, is reached from there).
  void grow(size_t i, const std::map<std::string, ContactPair>& pair_of) {
    const std::vector<std::string> adds(seen_contacts_.begin(), seen_contacts_.end());
    const std::vector<ContactPair> base = found_[i].pairs;
    if (base.size() >= 2)
      for (size_t drop = 0; drop < base.size(); ++drop) {
        std::vector<ContactPair> combo = base;
        combo.erase(combo.begin() + drop);
        for (int k = 0; k < tries_; ++k)
          if (walk(sampler_, found_[i].pool, dim_, k % 2 ? 0.02 : 0.1, combo, pose_)) record(pose_, combo);
      }
    for (const auto& name : adds) {
      if (std::find(found_[i].contacts.begin(), found_[i].contacts.end(), name) != found_[i].contacts.end()) continue;
      auto it = pair_of.find(name);
      if (it == pair_of.end()) continue;
      std::vector<ContactPair> combo = base;
      combo.push_back(it->second);
      for (int k = 0; k < tries_; ++k) {
        bool ok;
        if (k % 3 == 2)
          ok = sampler_.sample(combo, sampler_.random_rotation(), pose_);
        else
          ok = walk(sampler_, found_[i].pool, dim_, k % 3 ? 0.05 : 0.3, combo, pose_);
        if (ok) record(pose_, combo);
      }
    }
    follow_leads();
  }

 private:
  const TaskGeometry& g_;
  const int dim_;
  const int tries_;
  Sampler sampler_;
  EnumerationStatus& st_;
  std::vector<Found> found_;
  std::vector<std::pair<std::vector<ContactPair>, Pose>> leads_;
  size_t next_lead_ = 0;
  std::map<std::string, int> index_of_;
  std::set<std::string> seen_contacts_;
  Pose pose_;  // the pose each sample writes
};

// Single principal contacts whose A element can be reached from within the limits, sorted by
// name.
std::vector<ContactPair> reachable_single_contacts(const TaskGeometry& g) {
  const Task& task = g.task();
  const int dim = task.dim;
  const BodyGeometry& a = g.a();
  const BodyGeometry& b = g.b();
  double b_radius = 0;
  for (const auto& v : b.vertices) b_radius = std::max(b_radius, v.norm());
  Eigen::Vector3d lo(task.x.lo, task.y.lo, dim == 2 ? 0.0 : task.z.lo);
  Eigen::Vector3d hi(task.x.hi, task.y.hi, dim == 2 ? 0.0 : task.z.hi);
  lo.array() -= b_radius + task.contact_tolerance;
  hi.array() += b_radius + task.contact_tolerance;
  std::vector<ContactPair> singles;
  for (size_t ya = 0; ya < a.elements.size(); ++ya) {
    const Element& ae = a.elements[ya];
    if (!a.named(static_cast<int>(ya))) continue;
    const Eigen::Vector3d c = ae.center.cwiseMax(lo).cwiseMin(hi);
    if ((c - ae.center).norm() > ae.radius) continue;
    for (size_t xb = 0; xb < b.elements.size(); ++xb) {
      const Element& be = b.elements[xb];
      if (!principal_kind(dim, be.dim, ae.dim)) continue;
      singles.push_back({static_cast<int>(xb), static_cast<int>(ya), contact_name(be.name, ae.name)});
    }
  }
  std::sort(singles.begin(), singles.end(), [](const ContactPair& p, const ContactPair& q) { return p.name < q.name; });
  return singles;
}

// The poses of `f`'s pool that still classify into it, then more: mostly walks from the
// poses found (narrow CFs rarely come from random rotations), until the pool is four times the
// selection or the attempt budget is spent.
std::vector<Pose> gather_poses(const TaskGeometry& g, const EnumerationParams& params, const Found& f,
                               Sampler& sampler, Pose& pose, EnumerationStatus& st) {
  const int dim = g.task().dim;
  const int want = 4 * params.poses_per_cf;
  const int max_gather = std::max(40 * params.poses_per_cf, 400);
  std::vector<Pose> valid;
  for (const auto& p : f.pool)
    if (g.classify(p) == f.contacts) valid.push_back(p);
  for (int k = 0; k < max_gather && static_cast<int>(valid.size()) < want; ++k) {
    ++st.attempts;
    const bool ok = k % 4 == 0 ? sampler.sample(f.pairs, sampler.random_rotation(), pose)
                               : walk(sampler, valid, dim, k % 4 == 1 ? 0.05 : 0.25, f.pairs, pose);
    if (!ok || !g.in_limits(pose)) continue;
    if (g.classify(pose) != f.contacts || g.penetrates(pose)) continue;
    valid.push_back(pose);
  }
  return valid;
}

// Farthest-point selection of up to `count` poses, starting from the pose nearest the mean
// position.
std::vector<Pose> spread_poses(const std::vector<Pose>& valid, int count, int dim, double length) {
  CFID_DEMAND(!valid.empty());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : valid) mean += p.head<3>();
  mean /= static_cast<double>(valid.size());
  size_t first = 0;
  for (size_t k = 1; k < valid.size(); ++k)
    if ((valid[k].head<3>() - mean).norm() < (valid[first].head<3>() - mean).norm()) first = k;
  std::vector<Pose> out;
  std::vector<double> dist(valid.size(), 1e300);
  size_t next = first;
  while (static_cast<int>(out.size()) < count) {
    out.push_back(valid[next]);
    double best = 0;
    size_t arg = valid.size();
    for (size_t k = 0; k < valid.size(); ++k) {
      dist[k] = std::min(dist[k], pose_distance(valid[k], valid[next], dim, length));
      if (dist[k] > best) {
        best = dist[k];
        arg = k;
      }
    }
    if (arg == valid.size() || best <= 1e-12) break;  // no distinct pose left
    next = arg;
  }
  return out;
}

}  // namespace

CfGraph enumerate_contact_formations(const TaskGeometry& g, const EnumerationParams& params, EnumerationStatus* status) {
  if (params.poses_per_cf < 1) throw InputError("enumeration: poses_per_cf must be >= 1");
  if (params.search_samples < 0) throw InputError("enumeration: search_samples must be >= 0");
  const int dim = g.task().dim;
  EnumerationStatus st;
  CfSearch search(g, params, st);

  const std::vector<ContactPair> singles = reachable_single_contacts(g);
  st.candidate_contacts = static_cast<int>(singles.size());
  std::map<std::string, ContactPair> pair_of;
  for (const auto& s : singles) pair_of[s.name] = s;
  search.sample_singles(singles);
  search.follow_leads();
  std::vector<Found>& found = search.found();
  for (size_t i = 0; i < found.size(); ++i) {
    search.grow(i, pair_of);
    // The total grows while the search finds CFs: one more than found keeps the stage open.
    if (params.progress) params.progress("enumerate search", static_cast<long>(i + 1),
                                         static_cast<long>(found.size() + 1));
  }
  if (params.progress)
    params.progress("enumerate search", static_cast<long>(found.size()), static_cast<long>(found.size()));

  // Per CF: many poses realising exactly it, then a spread subset.
  const double length = 0.5 * g.b().size;
  CfGraph graph;
  if (params.progress) params.progress("enumerate poses", 0, static_cast<long>(found.size()));
  for (auto& f : found) {
    if (params.progress)
      params.progress("enumerate poses", static_cast<long>(graph.cfs.size()), static_cast<long>(found.size()));
    const std::vector<Pose> valid = gather_poses(g, params, f, search.sampler(), search.pose(), st);
    EnumeratedCf cf;
    cf.name = cf_name(f.contacts);
    cf.contacts = f.contacts;
    cf.poses = spread_poses(valid, params.poses_per_cf, dim, length);
    if (static_cast<int>(cf.poses.size()) < params.poses_per_cf) ++st.cfs_short_of_poses;
    graph.cfs.push_back(std::move(cf));
  }
  if (params.progress)
    params.progress("enumerate poses", static_cast<long>(found.size()), static_cast<long>(found.size()));
  std::sort(graph.cfs.begin(), graph.cfs.end(), [](const EnumeratedCf& p, const EnumeratedCf& q) {
    if (p.contacts.size() != q.contacts.size()) return p.contacts.size() < q.contacts.size();
    return p.name < q.name;
  });
  std::vector<std::vector<std::string>> sets;
  for (const auto& cf : graph.cfs) sets.push_back(cf.contacts);
  graph.edges = cf_graph_edges(g, sets);
  if (status) *status = st;
  return graph;
}

}  // namespace cfid::model
