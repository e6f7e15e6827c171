// The small exception hierarchy of cfid (after libfranka).
//
//   Error                 base of everything cfid throws
//   ├── InputError        bad user input: a file, a flag, a message, a config key.
//   │                     The message names the input and the place. Exit code 2.
//   ├── IoError           the outside world failed: a device went away, a write failed. Exit 1.
//   └── BudgetError       a resource limit (memory budget) would be exceeded. Exit 1.
//
// Broken invariants inside cfid are not exceptions: see CFID_DEMAND in demand.h.
#pragma once

#include <stdexcept>
#include <string>

namespace cfid {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InputError : public Error {
 public:
  using Error::Error;
};

class IoError : public Error {
 public:
  using Error::Error;
};

class BudgetError : public Error {
 public:
  using Error::Error;
};

// Exit codes shared by every cfid program.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,
  kExitBadInput = 2,
};

}  // namespace cfid
