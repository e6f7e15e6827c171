#include "estimator/model/contact_name.h"

#include <algorithm>

namespace cfid::model {

std::string contact_name(const std::string& b_element, const std::string& a_element) {
  return "B." + b_element + "/A." + a_element;
}

bool split_contact(const std::string& contact, std::string& b_element, std::string& a_element) {
  if (contact.size() < 8 || contact.compare(0, 2, "B.") != 0) return false;
  const size_t slash = contact.find("/A.");
  if (slash == std::string::npos || slash < 3) return false;
  b_element = contact.substr(2, slash - 2);
  a_element = contact.substr(slash + 3);
  return !a_element.empty() && a_element.find('/') == std::string::npos;
}

std::string cf_name(std::vector<std::string> contacts) {
  if (contacts.empty()) return "none";
  std::sort(contacts.begin(), contacts.end());
  std::string out;
  for (const auto& c : contacts) out += (out.empty() ? "" : " + ") + c;
  return out;
}

std::vector<std::string> split_cf_name(const std::string& name) {
  std::vector<std::string> out;
  if (name == "none" || name.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t k = name.find(" + ", start);
    out.push_back(name.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 3;
  }
  return out;
}

bool principal_kind(int task_dim, int b_dim, int a_dim) {
  if (task_dim == 2) return (b_dim == 0 && a_dim == 1) || (b_dim == 1 && a_dim == 0) || (b_dim == 1 && a_dim == 1);
  if (b_dim == 0) return a_dim == 2;
  if (a_dim == 0) return b_dim == 2;
  return b_dim >= 1 && a_dim >= 1;
}

}  // namespace cfid::model
