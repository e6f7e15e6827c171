// Params files: driver (drivers/process/driver_params.h), filter and decoder (through the
// estimator's config, and their YAML-node parsers on their own), estimator process params,
// exporter params (read from a file: the only entry point). The first byte picks the parser.
// Property: only cfid::InputError escapes (yaml-cpp's exceptions included).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/errors.h"
#include "common/yaml_params.h"
#include "drivers/process/driver_params.h"
#include "estimator/config/estimator_config.h"
#include "estimator/decode/decoder_yaml.h"
#include "estimator/filter/filter_params_yaml.h"
#include "estimator/process/process_params.h"
#include "planner_export/exporter.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

static std::string g_exporter_yaml;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  char tmpl[] = "/tmp/cfid_fuzz_params_XXXXXX";
  if (!mkdtemp(tmpl)) std::abort();
  static const std::string scratch = tmpl;
  std::atexit([] { std::filesystem::remove_all(scratch); });
  g_exporter_yaml = std::string(tmpl) + "/exporter.yaml";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 6) {
      case 0:
        (void)drivers::parse_driver_params(text, "ft_driver.yaml");
        break;
      case 1:
        (void)config::parse_estimator_config(text, "estimator.yaml");
        break;
      case 2:
        (void)filter::parse_filter_params(yaml::load_string(text, "filter.yaml"), "filter.yaml");
        break;
      case 3:
        (void)decode::parse_decoder_params(yaml::load_string(text, "decoder.yaml"), "decoder.yaml");
        break;
      case 4:
        (void)process::parse_process_params(text, "estimator.yaml");
        break;
      case 5: {
        FILE* f = std::fopen(g_exporter_yaml.c_str(), "wb");
        if (!f) std::abort();
        std::fwrite(text.data(), 1, text.size(), f);
        std::fclose(f);
        planner_export::ExporterParams p = planner_export::load_exporter_params(g_exporter_yaml);
        planner_export::validate(p);
        break;
      }
    }
  } catch (const InputError&) {
  }
  return 0;
}
