// cfid-monitor's message side (monitor/monitor.h) on whatever the bus carries: FT_WRENCH and
// CF_BELIEF bytes into a Monitor following a three-step plan of the bundled 2D model. The
// first byte picks the channel (even: FT_WRENCH, odd: CF_BELIEF), the next 8 the receipt
// time; the rest is the message. Properties: nothing throws; every FT_WRENCH is either
// published or counted exactly once; what is published passes the wire check, its step lies
// in [-1, n_steps), and leaving is latched (state LEFT never goes back).
#include <string>
#include <vector>

#include "lcmtypes/wire_check.h"
#include "monitor/monitor.h"
#include "planner_export/make_plan.h"
#include "tests/fuzz/fuzz_model.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

static plan::Plan* g_plan = nullptr;
static monitor::Monitor* g_monitor = nullptr;
static bool g_left = false;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const model::Model& m = fuzz::rect_model();
  std::vector<decode::DecodedStep> steps(3);
  const char* cfs[3] = {"B.v0/A.e2", "B.e0/A.e2", "B.v1/A.e2"};
  for (int i = 0; i < 3; ++i) {
    steps[i].cf = m.find_cf(cfs[i]);
    if (steps[i].cf < 0) std::abort();
    steps[i].t_start = i;
    steps[i].t_end = i + 0.9;
  }
  g_plan = new plan::Plan(planner_export::make_plan(m, steps, "fuzz", "viterbi"));
  g_monitor = new monitor::Monitor(*g_plan, m, monitor::TrackerParams{}, true);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const uint8_t kind = in.u8();
  const int64_t recv = in.i64();
  const std::string msg = in.rest();
  if (kind % 2 == 0) {
    const monitor::MonitorCounters before = g_monitor->counters();
    cfid::cf_progress_t out;
    const bool published = g_monitor->on_wrench_message(msg.data(), msg.size(), recv, out);
    const monitor::MonitorCounters& after = g_monitor->counters();
    const int64_t counted = (after.wrenches - before.wrenches) + (after.undecodable - before.undecodable) +
                            (after.invalid_wrenches - before.invalid_wrenches) +
                            (after.untrusted_wrenches - before.untrusted_wrenches);
    CFID_FUZZ_CHECK(counted == 1);
    CFID_FUZZ_CHECK(published == (after.wrenches == before.wrenches + 1));
    if (published) {
      std::vector<uint8_t> bytes(static_cast<size_t>(out.getEncodedSize()));
      CFID_FUZZ_CHECK(out.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
      CFID_FUZZ_CHECK(wire::check_wire<cfid::cf_progress_t>(bytes.data(), bytes.size()).empty());
      CFID_FUZZ_CHECK(out.step >= -1 && out.step < out.n_steps);
      CFID_FUZZ_CHECK(!g_left || out.state == cfid::cf_progress_t::LEFT);
      g_left = out.state == cfid::cf_progress_t::LEFT;
    }
  } else {
    g_monitor->on_belief_message(msg.data(), msg.size(), recv);
  }
  return 0;
}
