#include "estimator/model/model.h"

#include <algorithm>

namespace cfid::model {

int Model::find_cf(const std::string& name) const {
  for (int i = 0; i < n_cf(); ++i)
    if (cfs[i].name == name) return i;
  return -1;
}

bool Model::are_neighbours(int i, int j) const {
  const auto& n = cfs.at(i).neighbours;
  return std::find(n.begin(), n.end(), j) != n.end();
}

}  // namespace cfid::model
