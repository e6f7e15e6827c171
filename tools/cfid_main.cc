// `cfid`: the command line over cfid's libraries. Subcommands register themselves
// (tools/cmd_*.cc); this file only dispatches.
#include <cstdio>
#include <cstring>

#include "common/errors.h"
#include "tools/command.h"

namespace cfid::tools {

static std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

bool register_command(const Command& command) {
  registry().push_back(command);
  return true;
}

const std::vector<Command>& commands() { return registry(); }

}  // namespace cfid::tools

static void print_help(FILE* out) {
  std::fprintf(out,
               "usage: cfid COMMAND [ARGS...]   (cfid COMMAND --help for each)\n\n"
               "Contact formation identification from force/torque readings.\n\ncommands:\n");
  for (const auto& c : cfid::tools::commands()) std::fprintf(out, "  %-14s %s\n", c.name, c.summary);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    print_help(stderr);
    return cfid::kExitBadInput;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    print_help(stdout);
    return cfid::kExitOk;
  }
  for (const auto& c : cfid::tools::commands()) {
    if (std::strcmp(c.name, argv[1]) == 0) {
      cfid::tools::Args args(argv + 2, argv + argc);
      return c.run(args);
    }
  }
  std::fprintf(stderr, "cfid: unknown command '%s' (see cfid --help)\n", argv[1]);
  return cfid::kExitBadInput;
}
