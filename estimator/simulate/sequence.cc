#include "estimator/simulate/sequence.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/errors.h"
#include "estimator/simulate/sim_rng.h"

namespace cfid::simulate {

using model::Model;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::vector<std::string> parse_sequence(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  int index = 0;
  while (std::getline(in, item, ';')) {
    ++index;
    item = trim(item);
    if (item.empty())
      throw InputError("--sequence: step " + std::to_string(index) + " is empty");
    out.push_back(item);
  }
  if (!text.empty() && text.back() == ';')
    throw InputError("--sequence: step " + std::to_string(index + 1) + " is empty");
  if (out.empty()) throw InputError("--sequence: no steps given");
  return out;
}

void check_sequence(const Model& model, const std::vector<std::string>& seq) {
  if (model.n_cf() == 0) throw InputError("model: has no contact formations");
  int n_cf = 0;
  int prev = -2;  // -2: before the start, -1: none
  for (size_t k = 0; k < seq.size(); ++k) {
    const std::string step = "--sequence step " + std::to_string(k + 1);
    const int cf = seq[k] == "none" ? -1 : model.find_cf(seq[k]);
    if (cf == -1 && seq[k] != "none")
      throw InputError(step + ": unknown CF '" + seq[k] + "' (not in the model)");
    if (cf >= 0) {
      ++n_cf;
      if (model.cfs[cf].poses.empty())
        throw InputError(step + ": CF '" + seq[k] + "' has no pose samples in the model");
      for (const auto& p : model.cfs[cf].poses)
        if (p.cone.generators.cols() == 0 || p.cone.generators.rows() != model.wrench_dim())
          throw InputError(step + ": CF '" + seq[k] + "' has a pose sample without a wrench cone");
    }
    if (prev != -2) {
      const std::string transition = " (" + seq[k - 1] + " -> " + seq[k] + ")";
      if (prev == cf) throw InputError(step + transition + ": repeats the previous step");
      if (prev >= 0 && cf >= 0 && !model.are_neighbours(prev, cf))
        throw InputError(step + transition +
                         ": not a graph transition (neither contact set contains the other; "
                         "go through 'none' for a gap)");
    }
    prev = cf;
  }
  if (n_cf == 0) throw InputError("--sequence: no contact formation in it (only 'none')");
}

std::vector<std::string> random_walk(const Model& model, const SimParams& params, uint64_t seed) {
  if (model.n_cf() == 0) throw InputError("model: has no contact formations");
  SimRng rng(seed ^ 0x5eed5eed5eedULL);
  const int lo = static_cast<int>(std::ceil(params.walk_length.lo));
  const int hi = std::max(lo, static_cast<int>(std::floor(params.walk_length.hi)));
  const int length = lo + rng.pick(hi - lo + 1);
  std::vector<std::string> seq;
  int cf = rng.pick(model.n_cf());
  seq.push_back(model.cfs[cf].name);
  for (int k = 1; k < length; ++k) {
    const auto& nb = model.cfs[cf].neighbours;
    const bool gap = nb.empty() || rng.uniform_positive() < params.walk_gap_probability;
    if (gap) {
      if (model.n_cf() == 1) break;
      seq.push_back("none");
      int next = rng.pick(model.n_cf() - 1);
      cf = next >= cf ? next + 1 : next;
    } else {
      cf = nb[rng.pick(static_cast<int>(nb.size()))];
    }
    seq.push_back(model.cfs[cf].name);
  }
  return seq;
}

}  // namespace cfid::simulate
