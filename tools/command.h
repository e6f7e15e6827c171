// The `cfid` command line: a thin dispatcher. Each subcommand lives in a tools/cmd_*.cc
// file and registers itself with CFID_COMMAND; it calls into the libraries and returns an
// exit code (0 ok, 1 failure, 2 bad usage or bad input).
#pragma once

#include <string>
#include <vector>

namespace cfid::tools {

// argv-style arguments after the subcommand name.
using Args = std::vector<std::string>;
using CommandFn = int (*)(const Args& args);

struct Command {
  const char* name;     // "identify", "model", ...
  const char* summary;  // one line for `cfid --help`
  CommandFn run;
};

bool register_command(const Command& command);
const std::vector<Command>& commands();

}  // namespace cfid::tools

#define CFID_COMMAND_CONCAT2(a, b) a##b
#define CFID_COMMAND_CONCAT(a, b) CFID_COMMAND_CONCAT2(a, b)
#define CFID_COMMAND(name, summary, fn)                                        \
  static const bool CFID_COMMAND_CONCAT(cfid_command_registered_, __LINE__) = \
      ::cfid::tools::register_command({name, summary, fn})
