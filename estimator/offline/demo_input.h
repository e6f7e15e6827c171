// A demonstration as the offline commands read it: a demo CSV (docs/formats.md) or an LCM log
// of cfid.wrench_t events (what lcm-logger records of the chain).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/wrench.h"
#include "estimator/filter/filter_params.h"

namespace cfid::offline {

struct DemoReadReport {
  size_t events = 0;          // LCM log: events on the channel
  size_t decode_errors = 0;   // LCM log: malformed messages (lcmtypes/wire_check.h), skipped
  size_t out_of_order = 0;    // LCM log: samples whose time did not increase (skipped)
  // LCM log, with `measurement` given: wrenches that are no measurement (filter::input_problem:
  // NaN, infinite, implausible), skipped before they set the time order, as the estimator does
  size_t invalid = 0;
  size_t implausible = 0;     //   of which beyond max_force / max_torque
  // The first problems (at most kMaxProblems), each naming the file and the event number
  // ("run.lcmlog: event 17 (FT_WRENCH): cfid.wrench_t: ...").
  static constexpr size_t kMaxProblems = 10;
  std::vector<std::string> problems;
};

// `.lcmlog` (or a file starting with LCM's log magic): events of `channel` (cfid.wrench_t),
// t = utime relative to the first event, in s; events whose utime cannot be a sample's time
// (wire::utime_problem against the event's log time) or does not increase are skipped, and,
// with `measurement`, wrenches that are no measurement under those filter params (so that a
// hostile wrench far ahead cannot shut out the rest). Otherwise a demo CSV.
// Throws cfid::InputError for unreadable or empty input.
std::vector<WrenchSample> read_demo(const std::string& path, const std::string& channel = "FT_WRENCH",
                                    DemoReadReport* report = nullptr,
                                    const filter::FilterParams* measurement = nullptr);

}  // namespace cfid::offline
