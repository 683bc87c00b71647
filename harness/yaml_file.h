// Reading a study or methods file: one place for what is refused before any key is looked at.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace equivbench {

// The parsed file, or an undefined node (`!node`) after a problem naming the file (and the line where
// one is to blame) is appended to `problems`. Refused: a missing or unreadable file, one over 4 MiB, bytes
// that are not printable UTF-8, YAML syntax errors, nesting deeper than yaml-cpp's parser allows, a tree
// that expands through its aliases to more than 200,000 nodes (an alias bomb). Duplicate keys (which
// yaml-cpp keeps, a lookup taking the first) are reported as problems but the tree is returned.
YAML::Node load_yaml_file(const std::string& path, std::vector<std::string>* problems);

}  // namespace equivbench
