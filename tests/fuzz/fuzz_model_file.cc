// Model files (estimator/model/model_file.h decode_model_file). The input is the payload: the
// harness puts a valid header (magic, version, byte order, size, SHA-256) around it, so the
// fuzzer reaches the payload's parser. Properties: only cfid::InputError escapes; a decoded
// model encodes into a file that decodes to a model with the same payload (a fixed point).
#include <cstdint>
#include <string>

#include "common/errors.h"
#include "common/sha256.h"
#include "estimator/model/model_file.h"
#include "tests/fuzz/fuzz_model.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string payload(reinterpret_cast<const char*>(data), size);
  try {
    model::Model m = model::decode_model_file(fuzz::wrap_model_payload(payload), "fuzz.cfm");
    const std::string once = model::encode_model_file(m);
    model::Model again = model::decode_model_file(once, "once.cfm");
    CFID_FUZZ_CHECK(model::encode_model_file(again) == once);
  } catch (const InputError&) {
  }
  return 0;
}
