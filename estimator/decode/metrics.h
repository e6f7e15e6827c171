// Scores of an identified plan against the truth of a demonstration (`cfid eval`):
//   frame accuracy   over in-contact samples (label not "none"): the CF of the plan step whose
//                    [t_start, t_end] contains t, else "none", against the label
//                    (the per-sample labels of docs/formats.md, "Demonstrations");
//   exact sequence   the plan's step CFs in order equal the demonstrated sequence;
//   edit distance    Levenshtein distance between the two sequences (CF names as symbols);
//   boundary error   for each true segment's start and end, the distance to the nearest plan
//                    step boundary (a t_start or t_end); the mean, in s.
#pragma once

#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "estimator/decode/decoder.h"
#include "estimator/model/model.h"

namespace cfid::decode {

struct TruthSegment {
  std::string cf;
  double t_start = 0, t_end = 0;
};
struct Truth {
  std::vector<std::string> sequence;
  std::vector<TruthSegment> segments;
};

// From labels: runs of one CF (not "none"), runs under min_run_s dropped, then equal
// neighbours merged (as the physics-dev truth files define `sequence`).
Truth truth_from_labels(const std::vector<LabelSample>& labels, double min_run_s = 0.03);
// truth.json (`cfid-truth/1`): `sequence` and `segments`. Throws cfid::InputError.
Truth read_truth_json(const std::string& path);

struct Scores {
  double frame_accuracy = 0;
  int frames = 0;
  bool exact_sequence = false;
  int edit_distance = 0;
  double boundary_error_s = 0;
  int boundaries = 0;
};

Scores score_plan(const std::vector<DecodedStep>& steps, const model::Model& model,
                  const std::vector<LabelSample>& labels, const Truth& truth);

int edit_distance(const std::vector<std::string>& a, const std::vector<std::string>& b);

}  // namespace cfid::decode
