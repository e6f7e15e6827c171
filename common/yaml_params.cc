#include "common/yaml_params.h"

#include <cmath>
#include <utility>
#include <vector>

#include "common/atomic_file.h"

namespace cfid::yaml {

std::string where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

YAML::Node load_string(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

YAML::Node load_file(const std::string& path) { return load_string(read_file(path), path); }

static std::string key_name(const std::string& context, const char* key) {
  return context.empty() ? std::string(key) : context + "." + key;
}

void check_keys(const YAML::Node& map, const std::string& file, const std::string& context,
                std::initializer_list<const char*> allowed) {
  if (!map.IsMap()) {
    throw InputError(where(file, map) + ": '" + (context.empty() ? "document" : context) +
                     "' must be a mapping");
  }
  std::vector<std::pair<std::string, YAML::Mark>> seen;
  for (const auto& kv : map) {
    // A key that is a list or a mapping ("{[1, 2]: 3}") names nothing: as<std::string>() would
    // throw yaml-cpp's BadConversion out of an API that promises InputError.
    if (!kv.first.IsScalar())
      throw InputError(where(file, kv.first) + ": '" + (context.empty() ? "document" : context) +
                       "': a key must be a plain name, not a list or a mapping");
    const std::string k = kv.first.as<std::string>();
    // yaml-cpp keeps both entries of a repeated key and lookups see the first: refuse it
    // rather than let one of two values win silently.
    for (const auto& [name, mark] : seen)
      if (name == k)
        throw InputError(where(file, kv.first) + ": key '" + key_name(context, k.c_str()) +
                         "' given twice (first at line " + std::to_string(mark.line + 1) + ")");
    seen.emplace_back(k, kv.first.Mark());
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError(where(file, kv.first) + ": unknown key '" + key_name(context, k.c_str()) +
                       "' (known: " + list + ")");
    }
  }
}

static YAML::Node require(const YAML::Node& map, const char* key, const std::string& file,
                          const std::string& context) {
  // operator[] on a scalar or a list throws yaml-cpp's BadSubscript: say what is wrong instead.
  if (!map.IsMap())
    throw InputError(where(file, map) + ": '" + (context.empty() ? "document" : context) +
                     "': expected a mapping (key '" + key_name(context, key) + "')");
  YAML::Node n = map[key];
  if (!n) {
    throw InputError(where(file, map) + ": missing key '" + key_name(context, key) + "'");
  }
  return n;
}

double as_double(const YAML::Node& node, const std::string& file, const std::string& what) {
  if (!node.IsScalar()) throw InputError(where(file, node) + ": '" + what + "': expected a number");
  double v = 0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(where(file, node) + ": '" + what + "': expected a number, got '" +
                     node.Scalar() + "'");
  }
  if (!std::isfinite(v)) {
    throw InputError(where(file, node) + ": '" + what + "': must be finite, got '" +
                     node.Scalar() + "'");
  }
  return v;
}

double get_double(const YAML::Node& map, const char* key, const std::string& file,
                  const std::string& context) {
  return as_double(require(map, key, file, context), file, key_name(context, key));
}

int get_int(const YAML::Node& map, const char* key, const std::string& file,
            const std::string& context) {
  YAML::Node n = require(map, key, file, context);
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    return n.as<int>();
  } catch (const YAML::Exception&) {
    throw InputError(where(file, n) + ": '" + key_name(context, key) + "': expected an integer");
  }
}

bool get_bool(const YAML::Node& map, const char* key, const std::string& file,
              const std::string& context) {
  YAML::Node n = require(map, key, file, context);
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw InputError(where(file, n) + ": '" + key_name(context, key) +
                     "': expected true or false");
  }
}

std::string get_string(const YAML::Node& map, const char* key, const std::string& file,
                       const std::string& context) {
  YAML::Node n = require(map, key, file, context);
  if (!n.IsScalar()) {
    throw InputError(where(file, n) + ": '" + key_name(context, key) + "': expected a string");
  }
  return n.Scalar();
}

std::vector<double> get_doubles(const YAML::Node& map, const char* key, const std::string& file,
                                const std::string& context, int expected_size) {
  YAML::Node n = require(map, key, file, context);
  const std::string name = key_name(context, key);
  if (!n.IsSequence()) throw InputError(where(file, n) + ": '" + name + "': expected a list");
  if (expected_size >= 0 && static_cast<int>(n.size()) != expected_size) {
    throw InputError(where(file, n) + ": '" + name + "': expected " +
                     std::to_string(expected_size) + " numbers, got " + std::to_string(n.size()));
  }
  std::vector<double> out;
  for (const auto& e : n) out.push_back(as_double(e, file, name));
  return out;
}

void read(const YAML::Node& map, const char* key, double& out, const std::string& file,
          const std::string& context) {
  if (map[key]) out = get_double(map, key, file, context);
}
void read(const YAML::Node& map, const char* key, int& out, const std::string& file,
          const std::string& context) {
  if (map[key]) out = get_int(map, key, file, context);
}
void read(const YAML::Node& map, const char* key, bool& out, const std::string& file,
          const std::string& context) {
  if (map[key]) out = get_bool(map, key, file, context);
}
void read(const YAML::Node& map, const char* key, std::string& out, const std::string& file,
          const std::string& context) {
  if (map[key]) out = get_string(map, key, file, context);
}

}  // namespace cfid::yaml
