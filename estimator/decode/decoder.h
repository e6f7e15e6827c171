// Sequence decoders: from the filter's per-sample beliefs to plan steps (the identified CF
// sequence with times), after the paper's post-processing (section V-D) or by dynamic
// programming over the contact formation graph.
//
//   paper      clusters where the belief's arg-max changes; per cluster each CF's summed
//              belief; candidates without a graph transition from the previous choice are
//              dropped (edges of the digraph below); weights reduced by similarity
//              (model.gamma: the arg-max m's lead over a candidate c shrinks by gamma(c, m));
//              a layered weighted digraph clusters x candidates solved for the shortest path
//              (cost: -duration * log(mean weight) per node, transition_penalty per change).
//   viterbi    the most likely path over {no contact} + CFs with emission log max(p, floor),
//              a cost of transition_penalty nats per change, transitions only along graph
//              edges or through "no contact", and a minimum duration (min_step_s) built into
//              the trellis (each CF is a chain of sub-states). Offline, exact.
//   fixed-lag  the same trellis online: each sample is decided `lag_s` after it arrived by
//              tracing back from the current best state; memory bounded by the lag
//              (fixed_lag.h).
//
// Every decoder yields steps for contact periods only, consecutive steps never the same CF,
// each transition a graph edge or through no contact (a gap of no-contact samples), and
// steps shorter than min_step_s merged into their neighbours or dropped (tidy_steps; the
// trellis decoders cannot make short steps, the paper decoder keeps one only where dropping it
// would leave an invalid transition).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

#include "common/wrench.h"
#include "estimator/model/model.h"

namespace cfid::decode {

enum class Method { kPaper, kViterbi, kFixedLag };
const char* to_string(Method m);
// "paper" | "viterbi" | "fixed-lag"; throws cfid::InputError naming `what` otherwise.
Method parse_method(const std::string& text, const std::string& what);

struct DecoderParams {
  Method method = Method::kViterbi;
  double min_step_s = 0.03;          // shorter steps are merged or dropped
  // viterbi, fixed-lag: nats per CF change; ~0.1 s of contrary belief at 1 kHz and the
  // default belief floor (9.2 nats per sample) pays for one change.
  double transition_penalty = 1000;
  // paper: nats per change between clusters, whose leads the similarity index has already
  // shrunk (so a much smaller price for a change).
  double paper_penalty = 8;
  double belief_floor = 1e-4;        // probabilities below are taken as this (log domain)
  // viterbi: nats charged to a plan whose last contact step is not the task's goal (a
  // demonstration is of the assembly, and a person lets go once the part is home); 0 or a
  // task without a goal: no such prior. Online decoders do not know where the end is.
  double goal_end_penalty = 0;
  double lag_s = 1.0;                // fixed-lag: decision delay
  // The input's rate, not a config key: cfid-estimator sets it from filter.sample_rate_hz (so
  // process.nominal_rate_hz), the offline decoders from the samples' times. The fixed-lag
  // decoder counts its lag and minimum duration in samples, and every decoder weighs a
  // sample's evidence by its share of a 1 kHz step (common/sample_rate.h).
  double sample_rate_hz = 1000;
  int max_steps = 4096;              // fixed-lag online: steps kept (oldest final ones dropped)
};

// `decoder:` of a file; the defaults when the file has none. (The reader of a parsed YAML
// document, parse_decoder_params, is in decoder_yaml.h.)
DecoderParams load_decoder_params(const std::string& path);
void validate(const DecoderParams& params, const std::string& where = "decoder");

// The filter's output over a demonstration, one row per sample.
struct BeliefTrace {
  int n_cf = 0;
  std::vector<double> t;
  std::vector<double> p_none;
  std::vector<char> in_contact;
  std::vector<Wrench> wrench;
  std::vector<double> p;  // row-major, size() * n_cf

  size_t size() const { return t.size(); }
  const double* belief(size_t k) const { return p.data() + k * n_cf; }
  void push(double time, const Eigen::VectorXd& cf_belief, double none, bool contact,
            const Wrench& z);
};

// A decoded step: one CF held from t_start to t_end (plan/plan_file.h's plan::Step is its form
// in a plan file).
struct DecodedStep {
  int cf = -1;
  double t_start = 0, t_end = 0;
  double confidence = 0;               // mean posterior of cf over the step
  Wrench wrench_mean = Wrench::Zero();
  bool is_final = true;
  // Accumulators (sums over the step's samples).
  int samples = 0;
  double belief_sum = 0;
  Wrench wrench_sum = Wrench::Zero();
  void add(double t, double belief, const Wrench& z);
  void absorb(const DecodedStep& other);  // extend over another step's samples (keeps cf)
  void finish();                       // confidence and wrench_mean from the sums
};

// Steps from per-sample labels (CF index, -1 for no contact).
std::vector<DecodedStep> steps_from_labels(const BeliefTrace& trace, const std::vector<int>& labels);

// A transition between consecutive steps is valid when the CFs are graph neighbours or
// no-contact time lies between them (a gap longer than 1.5 sample periods `dt`).
bool valid_transition(const model::Model& model, const DecodedStep& a, const DecodedStep& b, double dt);

// Merges consecutive steps of the same CF (across a gap too short to be a gap), then merges or
// drops steps shorter than min_step_s, keeping every transition valid.
void tidy_steps(std::vector<DecodedStep>& steps, const model::Model& model, double min_step_s,
                double dt);

// The decoders. `dt`: the demonstration's median sample period.
std::vector<DecodedStep> decode_paper(const BeliefTrace& trace, const model::Model& model,
                                   const DecoderParams& params);
std::vector<DecodedStep> decode_viterbi(const BeliefTrace& trace, const model::Model& model,
                                     const DecoderParams& params);
std::vector<DecodedStep> decode_fixed_lag(const BeliefTrace& trace, const model::Model& model,
                                       const DecoderParams& params);
std::vector<DecodedStep> decode(const BeliefTrace& trace, const model::Model& model,
                             const DecoderParams& params);

// Median sample period of the trace (1e-3 when it has fewer than two samples).
double median_dt(const BeliefTrace& trace);

}  // namespace cfid::decode
