// A decoded step on the wire (cfid.cf_path_step_t in CF_PATH) and back: the estimator writes
// its decoder's steps with to_wire, the exporter reads them with from_wire. The one place
// that maps the fields, so that the two sides cannot drift apart.
#pragma once

#include <cfid/cf_path_step_t.hpp>
#include "estimator/decode/decoder.h"

namespace cfid::decode {

// Copies the step's wire fields (cf, times, confidence, mean wrench, is_final); the
// accumulators stay behind.
void to_wire(const DecodedStep& step, cfid::cf_path_step_t& out);
// The step as the decoder had it (accumulators empty). No check of its values: the reader
// checks the message first (planner_export steps_of).
DecodedStep from_wire(const cfid::cf_path_step_t& in);

}  // namespace cfid::decode
