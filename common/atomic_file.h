// Writing output files atomically: write to "PATH.tmp.PID", fsync, rename over PATH.
// A crash or kill while writing leaves either the old file or the new one, never a torn one.
#pragma once

#include <string>
#include <string_view>

namespace cfid {

// Throws cfid::IoError naming the path on any failure (the temporary is removed).
void write_file_atomically(const std::string& path, std::string_view contents);

// As above, but fails with IoError when PATH exists already (no overwrite; uses link(2)).
void write_new_file_atomically(const std::string& path, std::string_view contents);

// Reads a whole file; throws cfid::InputError("PATH: cannot open WHAT") when it cannot open
// it, InputError("PATH: read failed") when reading fails.
std::string read_file(const std::string& path, const std::string& what = "file");

}  // namespace cfid
