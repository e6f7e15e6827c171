#include "common/cli/args.h"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "common/errors.h"

namespace cfid::cli {

ArgParser::ArgParser(std::string program, std::string usage)
    : program_(std::move(program)), usage_(std::move(usage)) {}

void ArgParser::option(const std::string& name, const std::string& help,
                       const std::string& default_value) {
  specs_[name] = Spec{help, default_value, false};
  order_.push_back(name);
}

void ArgParser::flag(const std::string& name, const std::string& help) {
  specs_[name] = Spec{help, "", true};
  order_.push_back(name);
}

void ArgParser::positional(const std::string& name, const std::string& help) {
  positional_specs_.emplace_back(name, help);
}

std::string ArgParser::help() const {
  std::string out = "usage: " + usage_ + "\n";
  if (!positional_specs_.empty()) out += "\narguments:\n";
  for (const auto& p : positional_specs_) out += "  " + p.first + "\n      " + p.second + "\n";
  out += "\noptions:\n";
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    out += "  --" + name + (s.is_flag ? "" : " VALUE") + "\n      " + s.help;
    if (!s.is_flag && !s.default_value.empty()) out += " (default: " + s.default_value + ")";
    out += "\n";
  }
  out += "  --help\n      print this help\n";
  return out;
}

bool ArgParser::parse(const std::vector<std::string>& args) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    // "--name", "--name=value", or a one-letter "-o" (not a negative number).
    const bool long_option = a.size() > 2 && a.compare(0, 2, "--") == 0;
    const bool short_option = a.size() == 2 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1]));
    if (long_option || short_option) {
      std::string name = a.substr(long_option ? 2 : 1), value;
      bool inline_value = false;
      auto eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      auto it = specs_.find(name);
      if (it == specs_.end()) {
        throw InputError(program_ + ": unknown option '--" + name + "' (see --help)");
      }
      if (it->second.is_flag) {
        if (inline_value) throw InputError(program_ + ": '--" + name + "' takes no value");
        values_[name] = "1";
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= args.size()) throw InputError(program_ + ": '--" + name + "' needs a value");
        value = args[++i];
      }
      values_[name] = value;
      continue;
    }
    positionals_.push_back(a);
  }
  if (positionals_.size() != positional_specs_.size()) {
    std::string names;
    for (const auto& p : positional_specs_) names += " " + p.first;
    throw InputError(program_ + ": expected " + std::to_string(positional_specs_.size()) +
                     " argument(s)" + (names.empty() ? "" : " (" + names.substr(1) + ")") +
                     ", got " + std::to_string(positionals_.size()) + " (see --help)");
  }
  return true;
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  auto s = specs_.find(name);
  return s == specs_.end() ? std::string() : s->second.default_value;
}

double ArgParser::get_double(const std::string& name) const {
  std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0) {
    throw InputError(program_ + ": '--" + name + "': '" + v + "' is not a number");
  }
  return d;
}

long ArgParser::get_int(const std::string& name) const {
  std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  long d = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0) {
    throw InputError(program_ + ": '--" + name + "': '" + v + "' is not an integer");
  }
  return d;
}

}  // namespace cfid::cli
