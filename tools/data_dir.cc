#include "tools/data_dir.h"

#include <cstdlib>
#include <filesystem>

#ifndef CFID_BIN_TO_DATA
#define CFID_BIN_TO_DATA "../share/cfid"
#endif

namespace cfid::tools {

namespace fs = std::filesystem;

std::string data_dir() {
  if (const char* env = std::getenv("CFID_SOURCE_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return ".";
  const fs::path marker = fs::path("tools") / "plot_identify.py";
  const fs::path installed = (exe.parent_path() / CFID_BIN_TO_DATA).lexically_normal();
  if (fs::exists(installed / marker, ec)) return installed.string();
  for (auto dir = exe.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path())
    if (fs::exists(dir / marker, ec)) return dir.string();
  return ".";
}

}  // namespace cfid::tools
