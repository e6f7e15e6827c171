// Task YAML (estimator/model/task.h parse_task). The task's path lies in a sandbox folder
// holding the repo's test meshes (box.stl, box.obj, ...), so that relative `mesh:` keys reach
// real mesh files. Property: only cfid::InputError escapes (yaml-cpp's own exceptions
// included: parse_task promises InputError for every malformed file).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/errors.h"
#include "estimator/model/task.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

static std::string g_task_path;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  char tmpl[] = "/tmp/cfid_fuzz_task_XXXXXX";
  if (!mkdtemp(tmpl)) std::abort();
  static const std::string scratch = tmpl;
  std::atexit([] { std::filesystem::remove_all(scratch); });
  const std::filesystem::path dir = tmpl;
  const std::filesystem::path data = std::string(CFID_SOURCE_DIR) + "/tests/estimator/model/data";
  for (const auto& e : std::filesystem::directory_iterator(data))
    if (e.path().extension() != ".yaml") std::filesystem::copy_file(e.path(), dir / e.path().filename());
  g_task_path = (dir / "task.yaml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Device files (a mesh: /dev/zero never ends) are the operator's business, not the parser's.
  for (const char* dev : {"/dev", "/proc", "/sys"})
    if (text.find(dev) != std::string::npos) return -1;
  try {
    const model::Task task = model::parse_task(text, g_task_path);
    (void)model::body_radius(task);
  } catch (const InputError&) {
  }
  return 0;
}
