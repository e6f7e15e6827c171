// Model files (.cfm): one versioned binary file holding a whole Model.
//
// Layout (all integers little-endian; doubles IEEE-754 binary64 little-endian):
//   magic    8 bytes  "CFIDMDL\0"
//   version  u32      kModelFormatVersion
//   order    u32      0x01020304 written natively: refuses files from a big-endian writer
//   size     u64      payload bytes
//   hash     32 bytes SHA-256 of the payload (the model's content hash)
//   payload  the task, facet_cone_sides, the CFs (names, principal contacts, neighbours,
//            resulting cone, pose samples with contact points and cones), gamma_f, gamma,
//            gamma_iou. A built pose cone is stored as its complement and, per facet, the
//            indices of the generators that span it: loading recomputes its generators from
//            the contacts and its facets from those indices (wrench_space.h
//            restore_pose_cone), the same numbers the builder had. Other cones (made by hand)
//            are stored as generators, facets and complement.
// Loading checks every part and refuses truncated, corrupt or wrong-version files with a
// cfid::InputError that names the file and what is wrong.
#pragma once

#include <string>

#include "estimator/model/model.h"

namespace cfid::model {

constexpr unsigned kModelFormatVersion = 2;

// Serialises the model's content (without the header); its SHA-256 is the content hash.
std::string serialize_model_payload(const Model& model);

// Sets model.hash from the content and returns the whole file image.
std::string encode_model_file(Model& model);
// Parses a file image; `name` is used in error messages.
Model decode_model_file(const std::string& bytes, const std::string& name);

// Writes atomically. Sets model.hash.
void save_model(Model& model, const std::string& path);
// Throws cfid::InputError on a missing, truncated, corrupt or wrong-version file.
Model load_model(const std::string& path);

}  // namespace cfid::model
