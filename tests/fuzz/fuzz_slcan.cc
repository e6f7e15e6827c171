// slcan (drivers/transport/slcan.h). The first bytes give up to 7 split points; the rest is the
// adapter's byte stream. Properties: SlcanParser::feed gives the same events for the stream
// fed in pieces as fed whole (and byte by byte); every line that parse_frame_line accepts
// formats (format_frame_command) into a command that parses back to the same frame.
#include <algorithm>
#include <string>
#include <vector>

#include "drivers/transport/slcan.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;
using drivers::CanFrame;
using drivers::SlcanEvent;
using drivers::SlcanParser;

static bool same_frame(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.dlc != b.dlc || a.extended != b.extended || a.remote != b.remote ||
      a.device_utime != b.device_utime)
    return false;
  return a.remote || std::equal(a.data.begin(), a.data.begin() + a.dlc, b.data.begin());
}

static bool same_events(const std::vector<SlcanEvent>& a, const std::vector<SlcanEvent>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].kind != b[i].kind || a[i].text != b[i].text) return false;
    if (a[i].kind == SlcanEvent::kFrame && !same_frame(a[i].frame, b[i].frame)) return false;
  }
  return true;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  std::vector<size_t> cuts(in.u8() % 8);
  for (auto& c : cuts) c = in.u16();
  const std::string stream = in.rest();
  for (auto& c : cuts) c %= stream.size() + 1;
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(stream.size());

  SlcanParser whole;
  std::vector<SlcanEvent> whole_events;
  whole.feed(stream.data(), stream.size(), whole_events);

  SlcanParser pieces;
  std::vector<SlcanEvent> piece_events;
  size_t at = 0;
  for (size_t c : cuts) {
    pieces.feed(stream.data() + at, c - at, piece_events);
    at = c;
  }
  CFID_FUZZ_CHECK(same_events(whole_events, piece_events));

  SlcanParser bytes;
  std::vector<SlcanEvent> byte_events;
  for (char ch : stream) bytes.feed(&ch, 1, byte_events);
  CFID_FUZZ_CHECK(same_events(whole_events, byte_events));

  // Each line of the stream on its own.
  size_t start = 0;
  while (start <= stream.size()) {
    size_t end = stream.find('\r', start);
    if (end == std::string::npos) end = stream.size();
    const std::string line = stream.substr(start, end - start);
    CanFrame f;
    int ts = 0;
    if (SlcanParser::parse_frame_line(line, f, ts)) {
      const std::string cmd = SlcanParser::format_frame_command(f);
      CFID_FUZZ_CHECK(!cmd.empty() && cmd.back() == '\r');
      CanFrame g;
      int ts2 = 0;
      CFID_FUZZ_CHECK(SlcanParser::parse_frame_line(cmd.substr(0, cmd.size() - 1), g, ts2));
      CFID_FUZZ_CHECK(ts2 == -1 && same_frame(f, g));
    }
    start = end + 1;
  }
  return 0;
}
