// Helpers to load params structs from YAML with errors that name the file, the key and
// the line, and that refuse unknown keys (a typo must not silently fall back to a default).
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "common/errors.h"

namespace cfid::yaml {

// Where a node sits: "file.yaml:12:3".
std::string where(const std::string& file, const YAML::Node& node);

// Loads a YAML file; throws InputError("FILE: cannot read" / "FILE:LINE:COL: syntax ...").
YAML::Node load_file(const std::string& path);
YAML::Node load_string(const std::string& text, const std::string& name);

// Throws InputError when `map` (must be a map) has a key outside `allowed`.
void check_keys(const YAML::Node& map, const std::string& file, const std::string& context,
                std::initializer_list<const char*> allowed);

// Typed reads: throw InputError "FILE:LINE:COL: key 'ctx.key': expected a number, got ..."
double get_double(const YAML::Node& map, const char* key, const std::string& file,
                  const std::string& context);
int get_int(const YAML::Node& map, const char* key, const std::string& file,
            const std::string& context);
bool get_bool(const YAML::Node& map, const char* key, const std::string& file,
              const std::string& context);
std::string get_string(const YAML::Node& map, const char* key, const std::string& file,
                       const std::string& context);
std::vector<double> get_doubles(const YAML::Node& map, const char* key, const std::string& file,
                                const std::string& context, int expected_size = -1);

// Reads a scalar node as a finite double (NaN, inf, text: InputError).
double as_double(const YAML::Node& node, const std::string& file, const std::string& what);

// Optional variants: leave `out` alone when the key is absent.
void read(const YAML::Node& map, const char* key, double& out, const std::string& file,
          const std::string& context);
void read(const YAML::Node& map, const char* key, int& out, const std::string& file,
          const std::string& context);
void read(const YAML::Node& map, const char* key, bool& out, const std::string& file,
          const std::string& context);
void read(const YAML::Node& map, const char* key, std::string& out, const std::string& file,
          const std::string& context);

}  // namespace cfid::yaml
