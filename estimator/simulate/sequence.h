// CF sequences to simulate: parsed from `--sequence "CF;CF;..."`, checked against the model's
// graph, or drawn as random walks through it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "estimator/model/model.h"
#include "estimator/simulate/sim_params.h"

namespace cfid::simulate {

// Splits "CF;CF;..." at ';', trimming blanks; empty entries are an InputError.
std::vector<std::string> parse_sequence(const std::string& text);

// Checks the sequence against the model: known names (or "none"), each step a graph edge
// (ContactFormation::neighbours) or through "none", no repeats, at least one CF. Throws
// cfid::InputError naming the step ("--sequence step 2 (A -> B): not a graph transition").
void check_sequence(const model::Model& model, const std::vector<std::string>& sequence);

// A random walk through the graph (CF names, "none" for gaps), deterministic per seed.
std::vector<std::string> random_walk(const model::Model& model, const SimParams& params,
                                     uint64_t seed);

}  // namespace cfid::simulate
