// Where `cfid` finds the files it ships beside itself (tools/plot_identify.py, config/): the
// repository when it runs from a build tree, <prefix>/share/cfid when it runs installed.
#pragma once

#include <string>

namespace cfid::tools {

// $CFID_SOURCE_DIR when set; else, from the folder of the running binary, the first of: an
// installed tree's share/cfid (CFID_BIN_TO_DATA relative to bin/), a folder above that holds
// tools/plot_identify.py (the repository, for build/bin/cfid); else ".". Both layouts hold
// the same relative paths (tools/plot_identify.py, config/...).
std::string data_dir();

}  // namespace cfid::tools
