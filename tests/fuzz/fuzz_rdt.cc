// ATI RDT records (drivers/sensor/ati_rdt.h parse_rdt_record): one UDP datagram, with counts
// per unit taken from the first bytes. Properties: only 36-byte records parse, and their
// wrench is finite for any positive counts per unit.
#include <cmath>

#include "drivers/sensor/ati_rdt.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;
using namespace cfid::drivers;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const double cpf = 1.0 + in.u32();
  const double cpt = 1.0 + in.u32();
  const std::string record = in.rest();
  RawSample out;
  uint32_t seq = 0;
  const bool ok = parse_rdt_record(reinterpret_cast<const uint8_t*>(record.data()), record.size(),
                                   out, seq, cpf, cpt);
  CFID_FUZZ_CHECK(ok == (record.size() == 36));
  if (ok) CFID_FUZZ_CHECK(out.wrench.allFinite());
  return 0;
}
