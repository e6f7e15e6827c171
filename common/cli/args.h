// A small, strict option parser for cfid's programs: `--key value`, `--key=value`, flags,
// positionals. Unknown options and missing values are cfid::InputError (exit 2).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace cfid::cli {

class ArgParser {
 public:
  // `program` names the command in messages ("cfid identify"); `usage` is printed by --help.
  ArgParser(std::string program, std::string usage);

  void option(const std::string& name, const std::string& help, const std::string& default_value = "");
  void flag(const std::string& name, const std::string& help);
  // `count` positionals are required (extra ones are an error); names are for --help.
  void positional(const std::string& name, const std::string& help);

  // Returns false when --help was given (help has been printed to stdout).
  bool parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;        // option given or flag set
  std::string get(const std::string& name) const;  // value or default
  double get_double(const std::string& name) const;
  long get_int(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  std::string help() const;

 private:
  struct Spec {
    std::string help;
    std::string default_value;
    bool is_flag = false;
  };
  std::string program_, usage_;
  std::map<std::string, Spec> specs_;
  std::vector<std::string> order_;
  std::vector<std::pair<std::string, std::string>> positional_specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
};

}  // namespace cfid::cli
