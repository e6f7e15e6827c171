// The per-sample table that `cfid identify --plot` hands to tools/plot_identify.py: wrench,
// beliefs, the identified CF and the label of every sample, the CF names as comment lines.
#pragma once

#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "estimator/decode/decoder.h"
#include "estimator/model/model.h"

namespace cfid::offline {

// Columns t,fx,fy,fz,tx,ty,tz,p_none,p0..p<n-1>,identified,label; identified is the CF of the
// step holding t (-1: none); label is the nearest label within half a label period (-1:
// "none", -2: no label there or no labels given).
std::string format_plot_csv(const model::Model& model, const decode::BeliefTrace& trace,
                            const std::vector<decode::DecodedStep>& steps,
                            const std::vector<LabelSample>& labels);

}  // namespace cfid::offline
