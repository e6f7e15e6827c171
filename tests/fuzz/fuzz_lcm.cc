// LCM messages (lcmtypes/wire_check.h decode_checked) for every cfid type, then, for CF_PATH
// and CF_MODEL, the handler that consumes them: the exporter (planner_export/exporter.h
// on_path_message / on_model_message) over the bundled 2D model, writing plans into a
// scratch folder. The first byte picks the type, the next 8 the receipt time; the rest is the
// message. Properties: decode_checked never throws and accepts only what check_wire accepts;
// an accepted message re-encodes to its size and passes the check again; the exporter lets no
// exception out and writes plans only inside its folder.
#include <dirent.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "lcmtypes/wire_check.h"
#include "planner_export/exporter.h"
#include "tests/fuzz/fuzz_model.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

static std::string g_out_dir;
static planner_export::Exporter* g_exporter = nullptr;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  char tmpl[] = "/tmp/cfid_fuzz_lcm_XXXXXX";
  if (!mkdtemp(tmpl)) std::abort();
  static const std::string scratch = tmpl;
  std::atexit([] { std::filesystem::remove_all(scratch); });
  g_out_dir = tmpl;
  planner_export::ExporterParams params;
  params.out_dir = g_out_dir;
  params.source = "fuzz";
  g_exporter = new planner_export::Exporter(fuzz::rect_model(), params);
  return 0;
}

template <typename T>
static void roundtrip(const std::string& msg) {
  T out;
  std::string why;
  const bool ok = wire::decode_checked(msg.data(), msg.size(), out, &why);
  CFID_FUZZ_CHECK(ok == wire::check_wire<T>(msg.data(), msg.size()).empty());
  CFID_FUZZ_CHECK(ok || !why.empty());
  if (!ok) return;
  const int n = out.getEncodedSize();
  CFID_FUZZ_CHECK(n == static_cast<int>(msg.size()));
  std::vector<char> again(n);
  CFID_FUZZ_CHECK(out.encode(again.data(), 0, n) == n);
  CFID_FUZZ_CHECK(wire::check_wire<T>(again.data(), again.size()).empty());
}

static void clean_out_dir() {
  DIR* d = opendir(g_out_dir.c_str());
  if (!d) std::abort();
  while (dirent* e = readdir(d))
    if (e->d_name[0] != '.' || (e->d_name[1] && std::string(e->d_name) != ".."))
      std::remove((g_out_dir + "/" + e->d_name).c_str());
  closedir(d);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const uint8_t kind = in.u8();
  const int64_t recv = in.i64();
  const std::string msg = in.rest();
  switch (kind % 12) {
    case 0: roundtrip<cfid::wrench_t>(msg); break;
    case 1: roundtrip<cfid::ft_raw_t>(msg); break;
    case 2: roundtrip<cfid::ft_command_t>(msg); break;
    case 3: roundtrip<cfid::robot_state_t>(msg); break;
    case 4: roundtrip<cfid::ft_status_t>(msg); break;
    case 5: roundtrip<cfid::cf_belief_t>(msg); break;
    case 6: roundtrip<cfid::cf_model_t>(msg); break;
    case 7: roundtrip<cfid::cf_path_t>(msg); break;
    case 8: roundtrip<cfid::cf_status_t>(msg); break;
    case 9:
      g_exporter->on_model_message(msg.data(), msg.size(), recv, "CF_MODEL");
      break;
    case 10: {
      (void)g_exporter->on_path_message(msg.data(), msg.size(), recv, "CF_PATH");
      if (kind & 0x80) (void)g_exporter->flush();
      clean_out_dir();
      break;
    }
    case 11: roundtrip<cfid::object_pose_t>(msg); break;
  }
  return 0;
}
