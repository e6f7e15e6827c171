#include "estimator/decode/decoder.h"
#include "estimator/decode/decoder_yaml.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"
#include "common/sample_rate.h"
#include "common/yaml_params.h"
#include "estimator/decode/fixed_lag.h"
#include "estimator/decode/trellis.h"

namespace cfid::decode {

const char* to_string(Method m) {
  switch (m) {
    case Method::kPaper: return "paper";
    case Method::kViterbi: return "viterbi";
    case Method::kFixedLag: return "fixed-lag";
  }
  return "?";
}

Method parse_method(const std::string& text, const std::string& what) {
  if (text == "paper") return Method::kPaper;
  if (text == "viterbi") return Method::kViterbi;
  if (text == "fixed-lag") return Method::kFixedLag;
  throw InputError(what + ": '" + text + "' is not a decoder (paper, viterbi, fixed-lag)");
}

DecoderParams parse_decoder_params(const YAML::Node& document, const std::string& file) {
  // Constructed, never assigned: `node = ...` on a yaml-cpp node that aliases `document`
  // would overwrite the document itself (and hide the other sections from later parsers).
  const YAML::Node node =
      document.IsMap() && document["decoder"] ? document["decoder"] : document;
  DecoderParams p;
  if (node.IsNull()) return p;
  const std::string ctx = "decoder";
  cfid::yaml::check_keys(node, file, ctx,
                         {"method", "min_step_s", "transition_penalty", "paper_penalty", "belief_floor", "lag_s",
                          "max_steps", "goal_end_penalty"});
  if (node["method"])
    p.method = parse_method(cfid::yaml::get_string(node, "method", file, ctx),
                            cfid::yaml::where(file, node["method"]) + ": key 'decoder.method'");
  cfid::yaml::read(node, "min_step_s", p.min_step_s, file, ctx);
  cfid::yaml::read(node, "transition_penalty", p.transition_penalty, file, ctx);
  cfid::yaml::read(node, "paper_penalty", p.paper_penalty, file, ctx);
  cfid::yaml::read(node, "belief_floor", p.belief_floor, file, ctx);
  cfid::yaml::read(node, "goal_end_penalty", p.goal_end_penalty, file, ctx);
  cfid::yaml::read(node, "lag_s", p.lag_s, file, ctx);
  cfid::yaml::read(node, "max_steps", p.max_steps, file, ctx);
  validate(p, file);
  return p;
}

DecoderParams load_decoder_params(const std::string& path) {
  const YAML::Node doc = cfid::yaml::load_file(path);
  if (!doc.IsMap() || !doc["decoder"]) return DecoderParams{};
  return parse_decoder_params(doc, path);
}

void validate(const DecoderParams& p, const std::string& where) {
  std::string problems;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) problems += (problems.empty() ? "" : "; ") + what;
  };
  need(std::isfinite(p.min_step_s) && p.min_step_s >= 0 && p.min_step_s < 10,
       "decoder.min_step_s: must be in [0, 10) s");
  need(std::isfinite(p.transition_penalty) && p.transition_penalty >= 0,
       "decoder.transition_penalty: must be >= 0");
  need(std::isfinite(p.paper_penalty) && p.paper_penalty >= 0, "decoder.paper_penalty: must be >= 0");
  need(std::isfinite(p.goal_end_penalty) && p.goal_end_penalty >= 0,
       "decoder.goal_end_penalty: must be >= 0");
  need(std::isfinite(p.belief_floor) && p.belief_floor > 0 && p.belief_floor < 1,
       "decoder.belief_floor: must be in (0, 1)");
  need(std::isfinite(p.lag_s) && p.lag_s > 0 && p.lag_s <= 60, "decoder.lag_s: must be in (0, 60] s");
  need(std::isfinite(p.sample_rate_hz) && p.sample_rate_hz > 0 && p.sample_rate_hz <= 1e5,
       "decoder.sample_rate_hz: must be in (0, 100000]");
  need(p.max_steps >= 2, "decoder.max_steps: must be >= 2");
  if (!problems.empty()) throw InputError(where + ": " + problems);
}

void BeliefTrace::push(double time, const Eigen::VectorXd& cf_belief, double none, bool contact,
                       const Wrench& z) {
  t.push_back(time);
  p_none.push_back(none);
  in_contact.push_back(contact ? 1 : 0);
  wrench.push_back(z);
  for (int c = 0; c < n_cf; ++c) p.push_back(cf_belief[c]);
}

void DecodedStep::add(double t, double belief, const Wrench& z) {
  if (samples == 0) t_start = t;
  t_end = t;
  ++samples;
  belief_sum += belief;
  wrench_sum += z;
}

void DecodedStep::absorb(const DecodedStep& o) {
  t_start = std::min(t_start, o.t_start);
  t_end = std::max(t_end, o.t_end);
  samples += o.samples;
  belief_sum += o.belief_sum;
  wrench_sum += o.wrench_sum;
}

void DecodedStep::finish() {
  confidence = samples ? belief_sum / samples : 0;
  wrench_mean = samples ? Wrench(wrench_sum / samples) : Wrench(Wrench::Zero());
}

double median_dt(const BeliefTrace& trace) {
  const double dt = median_interval(trace.size(), [&](size_t k) { return trace.t[k]; });
  return dt > 0 ? dt : 1e-3;
}

std::vector<DecodedStep> steps_from_labels(const BeliefTrace& trace, const std::vector<int>& labels) {
  std::vector<DecodedStep> out;
  int current = -1;
  for (size_t k = 0; k < trace.size(); ++k) {
    const int c = labels[k];
    if (c < 0) {
      current = -1;
      continue;
    }
    if (c != current) {
      out.emplace_back();
      out.back().cf = c;
      current = c;
    }
    out.back().add(trace.t[k], trace.belief(k)[c], trace.wrench[k]);
  }
  for (auto& s : out) s.finish();
  return out;
}

bool valid_transition(const model::Model& model, const DecodedStep& a, const DecodedStep& b, double dt) {
  if (b.t_start - a.t_end > 1.5 * dt) return true;  // through no contact
  return a.cf != b.cf && model.are_neighbours(a.cf, b.cf);
}

static double duration(const DecodedStep& s, double dt) { return s.t_end - s.t_start + dt; }

void tidy_steps(std::vector<DecodedStep>& steps, const model::Model& model, double min_step_s,
                double dt) {
  auto contiguous = [&](const DecodedStep& a, const DecodedStep& b) {
    return b.t_start - a.t_end <= 1.5 * dt;
  };
  auto merge_equal = [&]() {
    std::vector<DecodedStep> out;
    for (const auto& s : steps) {
      if (!out.empty() && out.back().cf == s.cf && contiguous(out.back(), s)) out.back().absorb(s);
      else out.push_back(s);
    }
    steps.swap(out);
  };
  merge_equal();
  // Repeatedly remove the shortest step below min_step_s whose removal keeps the path valid.
  for (;;) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(steps.size()); ++i) {
      if (duration(steps[i], dt) >= min_step_s) continue;
      const bool has_prev = i > 0, has_next = i + 1 < static_cast<int>(steps.size());
      bool ok = true;
      if (has_prev && has_next) {
        // Without step i, a -> b must be the same CF, an edge, or keep no-contact time
        // between them (a gap on either side of step i).
        const DecodedStep& a = steps[i - 1];
        const DecodedStep& b = steps[i + 1];
        const bool gap = !contiguous(a, steps[i]) || !contiguous(steps[i], b);
        ok = a.cf == b.cf || model.are_neighbours(a.cf, b.cf) || gap;
      }
      if (ok && (best < 0 || duration(steps[i], dt) < duration(steps[best], dt))) best = i;
    }
    if (best < 0) break;
    DecodedStep s = steps[best];
    const int n = static_cast<int>(steps.size());
    const bool prev_touch = best > 0 && contiguous(steps[best - 1], s);
    const bool next_touch = best + 1 < n && contiguous(s, steps[best + 1]);
    // Give its time to a contiguous neighbour (the earlier one when both touch); the
    // neighbour's confidence and wrench stay its own means.
    if (prev_touch) steps[best - 1].t_end = s.t_end;
    else if (next_touch) steps[best + 1].t_start = s.t_start;
    steps.erase(steps.begin() + best);
    merge_equal();
  }
  for (auto& s : steps) s.finish();
}

std::vector<DecodedStep> decode_viterbi(const BeliefTrace& trace, const model::Model& model,
                                     const DecoderParams& params) {
  const size_t n = trace.size();
  if (n == 0) return {};
  const double dt = median_dt(trace);
  const int k = std::max(1, static_cast<int>(std::lround(params.min_step_s / dt)));
  const Trellis trellis(model, k, params.transition_penalty, params.belief_floor,
                        step_share(1.0 / dt));
  const int s = trellis.n_states();
  std::vector<double> a(s), b(s);
  std::vector<int32_t> ints(n * trellis.ints_per_slice());
  std::vector<uint8_t> bytes(n * trellis.bytes_per_slice());
  // The goal-end prior: the path is traced back from the last in-contact sample, its state
  // chosen with the penalty on every CF but the goal (samples after it are no contact, which
  // any CF may end in at the same price).
  const int goal = model.task.goal.empty() ? -1 : model.find_cf(model.task.goal);
  size_t last_contact = n;
  if (params.goal_end_penalty > 0 && goal >= 0)
    for (size_t t = n; t-- > 0;)
      if (trace.in_contact[t]) {
        last_contact = t;
        break;
      }
  std::vector<double> at_last;
  trellis.start(trace.belief(0), trace.in_contact[0], a.data());
  if (last_contact == 0) at_last = a;
  for (size_t t = 1; t < n; ++t) {
    trellis.step(trace.belief(t), trace.in_contact[t], a.data(), b.data(),
                 ints.data() + t * trellis.ints_per_slice(),
                 bytes.data() + t * trellis.bytes_per_slice());
    a.swap(b);
    if (t == last_contact) at_last = a;
  }
  std::vector<int> labels(n, -1);
  size_t end = n;
  int state = trellis.argmax(a.data());
  if (!at_last.empty()) {
    for (int st = 1; st < s; ++st)
      if (trellis.cf_of(st) != goal) at_last[st] -= params.goal_end_penalty;
    state = trellis.argmax(at_last.data());
    end = last_contact + 1;
  }
  for (size_t t = end; t-- > 0;) {
    labels[t] = trellis.cf_of(state);
    if (t > 0)
      state = trellis.back(state, ints.data() + t * trellis.ints_per_slice(),
                           bytes.data() + t * trellis.bytes_per_slice());
  }
  auto steps = steps_from_labels(trace, labels);
  tidy_steps(steps, model, params.min_step_s, dt);
  return steps;
}

std::vector<DecodedStep> decode_paper(const BeliefTrace& trace, const model::Model& model,
                                   const DecoderParams& params) {
  const size_t n = trace.size();
  const int n_cf = trace.n_cf;
  if (n == 0) return {};
  const double dt = median_dt(trace);
  const double share = step_share(1.0 / dt);  // a sample's evidence: its share of 1 ms
  // Clusters: maximal in-contact runs with one arg-max; `gap_before` when no-contact samples
  // precede the cluster.
  struct Cluster {
    size_t begin = 0, end = 0;  // samples [begin, end)
    bool gap_before = true;
    std::vector<double> weight;  // summed belief per CF, then reduced by similarity
  };
  std::vector<Cluster> clusters;
  bool gap = true;
  int last_arg = -2;
  for (size_t t = 0; t < n; ++t) {
    if (!trace.in_contact[t]) {
      gap = true;
      last_arg = -2;
      continue;
    }
    const double* p = trace.belief(t);
    const int arg = static_cast<int>(std::max_element(p, p + n_cf) - p);
    if (arg != last_arg) {
      Cluster c;
      c.begin = t;
      c.gap_before = gap;
      c.weight.assign(n_cf, 0.0);
      clusters.push_back(std::move(c));
      last_arg = arg;
      gap = false;
    }
    Cluster& c = clusters.back();
    c.end = t + 1;
    for (int j = 0; j < n_cf; ++j) c.weight[j] += p[j];
  }
  if (clusters.empty()) return {};
  // Similarity: the cluster's arg-max m leads a candidate c by W(m) - W(c), but a wrench in
  // the overlap of similar cones says little about which of the two it is; the lead is reduced
  // by the percentage gamma(c, m): W'(c) = W(c) + gamma(c, m) (W(m) - W(c)).
  const bool have_gamma = model.gamma.rows() == n_cf && model.gamma.cols() == n_cf;
  for (auto& c : clusters) {
    const int m = static_cast<int>(std::max_element(c.weight.begin(), c.weight.end()) - c.weight.begin());
    if (!have_gamma) continue;
    for (int j = 0; j < n_cf; ++j) {
      const double g = std::min(1.0, std::max(0.0, model.gamma(j, m)));
      if (j != m && c.weight[j] > 0) c.weight[j] += g * (c.weight[m] - c.weight[j]);
    }
  }
  // Layered digraph, shortest path by dynamic programming. Node cost: -duration * log(mean
  // weight); edge cost: paper_penalty for a change; edges only to the same CF, a graph
  // neighbour, or anything across a no-contact gap. Candidates: weight > 0 (floored).
  const double inf = std::numeric_limits<double>::infinity();
  const size_t nc = clusters.size();
  std::vector<double> cost(nc * n_cf, inf);
  std::vector<int> from(nc * n_cf, -1);
  auto node_cost = [&](const Cluster& c, int j) {
    const double len = static_cast<double>(c.end - c.begin);
    const double mean = c.weight[j] / len;
    if (!(mean > 0)) return inf;
    return -len * share * std::log(std::max(mean, params.belief_floor));
  };
  for (int j = 0; j < n_cf; ++j) cost[j] = node_cost(clusters[0], j);
  for (size_t i = 1; i < nc; ++i) {
    for (int j = 0; j < n_cf; ++j) {
      const double here = node_cost(clusters[i], j);
      if (here == inf) continue;
      for (int q = 0; q < n_cf; ++q) {
        const double before = cost[(i - 1) * n_cf + q];
        if (before == inf) continue;
        const bool allowed = q == j || clusters[i].gap_before || model.are_neighbours(q, j);
        if (!allowed) continue;
        const double v = before + here + (q == j ? 0.0 : params.paper_penalty);
        if (v < cost[i * n_cf + j]) {
          cost[i * n_cf + j] = v;
          from[i * n_cf + j] = q;
        }
      }
    }
  }
  std::vector<int> choice(nc, -1);
  {
    int j = 0;
    for (int q = 1; q < n_cf; ++q)
      if (cost[(nc - 1) * n_cf + q] < cost[(nc - 1) * n_cf + j]) j = q;
    for (size_t i = nc; i-- > 0;) {
      choice[i] = j;
      if (i > 0) j = from[i * n_cf + j];
      if (j < 0) j = 0;  // unreachable: no path; keep going with CF 0 (cannot happen: same-CF edges)
    }
  }
  std::vector<int> labels(n, -1);
  for (size_t i = 0; i < nc; ++i)
    for (size_t t = clusters[i].begin; t < clusters[i].end; ++t) labels[t] = choice[i];
  auto steps = steps_from_labels(trace, labels);
  tidy_steps(steps, model, params.min_step_s, dt);
  return steps;
}

std::vector<DecodedStep> decode_fixed_lag(const BeliefTrace& trace, const model::Model& model,
                                       const DecoderParams& params) {
  DecoderParams p = params;
  const double dt = median_dt(trace);
  p.sample_rate_hz = 1.0 / dt;
  p.max_steps = std::max<int>(p.max_steps, static_cast<int>(trace.size()) + 2);
  FixedLagDecoder decoder(model, p);
  Eigen::VectorXd belief(trace.n_cf);
  for (size_t k = 0; k < trace.size(); ++k) {
    for (int c = 0; c < trace.n_cf; ++c) belief[c] = trace.belief(k)[c];
    decoder.push(trace.t[k], belief, trace.p_none[k], trace.in_contact[k], trace.wrench[k]);
  }
  decoder.finish();
  std::vector<DecodedStep> steps(decoder.steps().begin(), decoder.steps().end());
  tidy_steps(steps, model, params.min_step_s, dt);
  return steps;
}

std::vector<DecodedStep> decode(const BeliefTrace& trace, const model::Model& model,
                             const DecoderParams& params) {
  switch (params.method) {
    case Method::kPaper: return decode_paper(trace, model, params);
    case Method::kViterbi: return decode_viterbi(trace, model, params);
    case Method::kFixedLag: return decode_fixed_lag(trace, model, params);
  }
  return {};
}

}  // namespace cfid::decode
