// Names of contacts and contact formations (docs/formats.md): a contact is "B.<x>/A.<y>", a
// CF its contacts sorted by byte order and joined by " + " ("none" when it has none).
#pragma once

#include <string>
#include <vector>

namespace cfid::model {

// "B.<x>/A.<y>"; splitting returns false when the text is not of that form.
std::string contact_name(const std::string& b_element, const std::string& a_element);
bool split_contact(const std::string& contact, std::string& b_element, std::string& a_element);
// Canonical CF name: contacts sorted by byte order, joined by " + " ("none" when empty).
std::string cf_name(std::vector<std::string> contacts);
std::vector<std::string> split_cf_name(const std::string& name);
// Is (dim of B element, dim of A element) a principal-contact kind in a task of this dim?
bool principal_kind(int task_dim, int b_dim, int a_dim);

}  // namespace cfid::model
