#include "yaml_file.h"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>

namespace fs = std::filesystem;

namespace equivbench {
namespace {

// Nodes a file may expand to, counting every use of an alias: the catalogue has a few thousand; an
// alias bomb (anchors of lists of aliases of lists...) has billions and would hang any walk of the tree.
constexpr size_t kMaxYamlNodes = 200000;
constexpr uintmax_t kMaxYamlBytes = 4u << 20;  // a study or methods file is a page of text

// Walks the tree as the checks will (aliases expanded), reporting what yaml-cpp lets through: YAML
// requires unique keys, but yaml-cpp keeps every duplicate and a lookup silently takes the first; and a
// key that is a list or a mapping. Returns false as soon as more than `*budget` nodes have been seen.
bool check_keys(const std::string& path, const YAML::Node& node, std::vector<std::string>* problems, int depth,
                size_t* budget) {
  if (*budget == 0) return false;
  --*budget;
  if (depth > 64) return true;  // the checks of the study reject anything nested this deep
  if (node.IsSequence()) {
    for (const auto& item : node)
      if (!check_keys(path, item, problems, depth + 1, budget)) return false;
    return true;
  }
  if (!node.IsMap()) return true;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) {
      problems->push_back(path + ":" + std::to_string(line) +
                          ": a key must be a single value, not a list or a mapping");
    } else if (auto [it, fresh] = first_line.emplace(kv.first.Scalar(), line); !fresh) {
      problems->push_back(path + ":" + std::to_string(line) + ": '" + kv.first.Scalar() +
                          "': duplicate key (first at line " + std::to_string(it->second) +
                          "); YAML keys must be unique");
    }
    if (!check_keys(path, kv.first, problems, depth + 1, budget) ||
        !check_keys(path, kv.second, problems, depth + 1, budget))
      return false;
  }
  return true;
}

// The line (1-based) of the first byte that is not printable UTF-8 (YAML allows no C0 control but tab,
// LF and CR), or 0 when all of it is.
int first_unprintable_line(const std::string& text) {
  int line = 1;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return line;
    const size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (len == 0 || i + len > text.size()) return line;
    for (size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) return line;
    if (c == '\n') ++line;
    i += len;
  }
  return 0;
}

}  // namespace

YAML::Node load_yaml_file(const std::string& path, std::vector<std::string>* problems) {
  const YAML::Node refused(YAML::NodeType::Undefined);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    problems->push_back(path + ": file not found");
    return refused;
  }
  if (!fs::is_regular_file(path, ec)) {  // a directory would throw from deep inside the stream
    problems->push_back(path + ": " + (fs::is_directory(path, ec) ? "a directory" : "not a regular file") +
                        ", not a study or methods file");
    return refused;
  }
  if (const uintmax_t size = fs::file_size(path, ec); !ec && size > kMaxYamlBytes) {
    problems->push_back(path + ": " + fmt::format("{:.1f}", static_cast<double>(size) / (1 << 20)) + " MiB, over the " +
                        std::to_string(kMaxYamlBytes >> 20) +
                        " MiB a study or methods file may have: is it the right file?");
    return refused;
  }
  std::string text;
  try {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) throw std::runtime_error("read error");
  } catch (const std::exception&) {  // libstdc++'s filebuf throws on a read error
    problems->push_back(path + ": cannot read the file");
    return refused;
  }
  if (const int line = first_unprintable_line(text); line > 0) {
    problems->push_back(path + ":" + std::to_string(line) +
                        ": not UTF-8 text, or a control character (YAML files are printable UTF-8)");
    return refused;
  }
  try {
    YAML::Node root = YAML::Load(text);
    size_t budget = kMaxYamlNodes;
    if (!check_keys(path, root, problems, 0, &budget)) {
      problems->push_back(path + ": expands to more than " + std::to_string(kMaxYamlNodes) +
                          " YAML nodes through its aliases (an alias bomb?); refused");
      return refused;
    }
    return root;
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp words this one "bad file"
    problems->push_back(path + ":" + std::to_string(e.mark.line + 1) + ": nested deeper than YAML's parser allows (" +
                        std::to_string(e.depth()) + " levels)");
  } catch (const YAML::Exception& e) {
    problems->push_back(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  return refused;
}

}  // namespace equivbench
