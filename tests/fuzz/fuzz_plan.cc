// Plan files (plan/plan_file.h, plan/check.h). First byte odd: the rest is a plan file, parsed
// and checked against the bundled 2D model, and its formatting must be a fixed point of
// format_plan(parse_plan(.)). Even: the rest makes a Plan (fuzzed strings and steps) that
// format_plan writes; what an executor would trust (no control bytes, step values in range)
// must parse back to the same strings and to the same text. Only cfid::InputError escapes.
#include <cmath>
#include <cstring>
#include <string>

#include "common/errors.h"
#include "plan/check.h"
#include "plan/plan_file.h"
#include "tests/fuzz/fuzz_model.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)fuzz::rect_model();
  return 0;
}

static std::string fuzz_string(fuzz::Bytes& in) {
  std::string s(in.u8() % 24, '\0');
  in.take(s.data(), s.size());
  return s;
}

// Mostly numbers a plan holds (milli-units in int32 range), sometimes any 64 bits.
static double fuzz_double(fuzz::Bytes& in) {
  if (in.u8() & 1) return static_cast<int32_t>(in.u32()) / 1000.0;
  double d;
  uint64_t bits = static_cast<uint64_t>(in.i64());
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  if (data[0] & 1) {
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
      const plan::Plan p = plan::parse_plan(text, "fuzz.yaml");
      (void)plan::check_plan(p, fuzz::rect_model());
      const std::string once = plan::format_plan(p);
      CFID_FUZZ_CHECK(plan::format_plan(plan::parse_plan(once, "once.yaml")) == once);
    } catch (const InputError&) {
    }
    return 0;
  }
  fuzz::Bytes in(data + 1, size - 1);
  plan::Plan p;
  p.task = fuzz_string(in);
  p.model_hash = fuzz_string(in);
  p.source = fuzz_string(in);
  p.method = fuzz_string(in);
  p.created = "2026-12-18T12:00:00Z";
  bool trusted = true;
  for (const std::string* s : {&p.task, &p.model_hash, &p.source, &p.method})
    trusted &= plan::control_byte_problem(*s).empty();
  const int steps = in.u8() % 5;
  for (int k = 0; k < steps; ++k) {
    plan::Step s;
    s.cf = fuzz_string(in);
    trusted &= plan::control_byte_problem(s.cf).empty();
    const int contacts = in.u8() % 3;
    for (int c = 0; c < contacts; ++c) {
      s.contacts.push_back(fuzz_string(in));
      trusted &= plan::control_byte_problem(s.contacts.back()).empty();
    }
    s.t_start = fuzz_double(in);
    s.t_end = fuzz_double(in);
    s.confidence = fuzz_double(in);
    for (int i = 0; i < 6; ++i) s.wrench_mean[i] = fuzz_double(in);
    trusted &= plan::step_value_problem(s.t_start, s.t_end, s.confidence, s.wrench_mean.data()).empty();
    p.steps.push_back(s);
  }
  const std::string once = plan::format_plan(p);
  plan::Plan back;
  try {
    back = plan::parse_plan(once, "once.yaml");
  } catch (const InputError& e) {
    if (!trusted) return 0;
    std::fprintf(stderr, "%s\n%s\n", once.c_str(), e.what());
    CFID_FUZZ_CHECK(!"a trusted plan formats into text that parses");
  }
  CFID_FUZZ_CHECK(back.task == p.task && back.model_hash == p.model_hash &&
                  back.source == p.source && back.method == p.method);
  CFID_FUZZ_CHECK(back.steps.size() == p.steps.size());
  for (size_t k = 0; k < p.steps.size(); ++k) {
    CFID_FUZZ_CHECK(back.steps[k].cf == p.steps[k].cf);
    CFID_FUZZ_CHECK(back.steps[k].contacts == p.steps[k].contacts);
  }
  if (!trusted) return 0;  // beyond kMaxAbsTime, %.6f and the reader need not agree digit by digit
  const std::string twice = plan::format_plan(back);
  if (twice != once) std::fprintf(stderr, "once:\n%s\ntwice:\n%s\n", once.c_str(), twice.c_str());
  CFID_FUZZ_CHECK(twice == once);
  return 0;
}
