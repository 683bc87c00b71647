// EquivBench plugin ABI: the one header every plugin compiles against.
//
// A plugin is a shared library that exports exactly one C entry point,
//
//   extern "C" const equivbench::PluginDescriptor* equivbench_plugin_entry();
//
// (declare it with EQUIVBENCH_PLUGIN(descriptor)). The descriptor starts with a C-layout header
// (abi_version, struct_size) that the loader reads before anything else, so a plugin built for another
// ABI version is refused by number before any C++ member is touched.
//
// Only SDK types cross the boundary: structs of std::vector / std::array / std::string and plain
// numbers. No Eigen, PCL, Bullet or LibTorch type appears here, so each plugin picks its own libraries.
// Host and plugins must be built with the same C++ standard library (libstdc++ of Debian 12's g++);
// that is what "ABI" covers here, see docs/plugins.md for the versioning policy.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

// Bump on any change to a type in this header or in interfaces.h that an existing plugin could notice.
#define EQUIVBENCH_ABI_VERSION 5
#define EQUIVBENCH_SDK_VERSION "0.5.1"

#if defined(_WIN32)
#define EQUIVBENCH_EXPORT __declspec(dllexport)
#else
#define EQUIVBENCH_EXPORT __attribute__((visibility("default")))
#endif

namespace equivbench {

class Policy;
class Backend;
class Task;

enum class PluginKind : uint32_t { policy = 1, backend = 2, task = 3 };

// Type of a declared configuration key. Values travel as YAML scalar text and are parsed with
// the helpers of params.h; the host validates a study's values against these declarations.
enum class ParamType : uint32_t { boolean = 1, integer = 2, number = 3, text = 4 };

struct ParamSpec {
  std::string key;  // dotted name, e.g. "encoder.hidden"
  ParamType type = ParamType::text;
  std::string default_value;  // YAML scalar text; empty = no default (required when `required`)
  std::string doc;            // one line: what it controls, unit
  bool required = false;
};

// Named configuration values handed to a plugin: key -> YAML scalar text.
using ParamMap = std::map<std::string, std::string>;

// Result of an operation that can fail for a reason a user should read.
struct Status {
  bool ok = true;
  std::string message;
  static Status success() { return {}; }
  static Status error(std::string why) { return {false, std::move(why)}; }
  explicit operator bool() const { return ok; }
};

// A pre-training recipe a policy plugin offers: a shared "pretrain" cell per (task, recipe, seed).
struct RecipeSpec {
  std::string name;
  std::string doc;
  std::vector<ParamSpec> params;
};

// Capability names. A backend lists what it can simulate or deliver; a task lists what it needs from
// its backend; a policy's capabilities are free-form labels ("equivariant", "pretrain").
namespace capability {
inline constexpr std::string_view rigid = "rigid";              // boxes, spheres, floor contact
inline constexpr std::string_view articulated = "articulated";  // hinged flaps with stops
inline constexpr std::string_view cloth = "cloth";              // particle cloths, grasped by node
inline constexpr std::string_view hardware = "hardware";        // a real robot: no resets to sampled states
inline constexpr std::string_view observation = "observation";  // delivers its own clouds (Backend::observe)
inline constexpr std::string_view grips = "grips";              // closes its own grippers (Backend::grip)
inline constexpr std::string_view teleop = "teleop";            // reports an operator's commands (Backend::teleop)
}  // namespace capability

// What a task is, for the harness to validate and plan a study without instantiating the task.
struct TaskInfo {
  std::vector<std::string> setups;  // evaluation setups it supports
  int32_t effectors = 2;
  int32_t mesh_vertices = 0;        // pre-training mesh size V (0 = none)
  int32_t pretrain_group_size = 2;  // members per pre-training group
  // true: a pre-training sample is one rendered frame of the sampled (kinematic) state;
  // false: the expert script runs and every control step is a frame
  bool pretrain_snapshots = false;
};

// One methods-worth of factory: policy plugins may register several methods from one .so, each is a
// configuration of the same factory (see policies/methods.yaml).
struct PluginDescriptor {
  // --- C-layout header: read first, never reorder ---
  uint32_t abi_version = EQUIVBENCH_ABI_VERSION;
  uint32_t struct_size = sizeof(PluginDescriptor);
  // --- ABI-versioned part ---
  PluginKind kind = PluginKind::policy;
  std::string name;     // unique within its kind, e.g. "bullet", "equivact", "cloth_fold"
  std::string version;  // the plugin's own semantic version; part of every cell key it touches
  std::string doc;      // one line
  // backends: what they offer; tasks: the backend capabilities they need (names in `capability`)
  std::vector<std::string> capabilities;
  std::vector<ParamSpec> params;       // configuration keys accepted by create_*/train
  std::vector<RecipeSpec> recipes;     // policies only: pre-training recipes
  std::vector<std::string> libraries;  // "name version" of the main libraries it links, for the results context
  TaskInfo task;                       // tasks only
  // factories: exactly the one matching `kind` is set
  std::function<std::unique_ptr<Policy>()> create_policy;
  std::function<std::unique_ptr<Backend>(const ParamMap&)> create_backend;
  std::function<std::unique_ptr<Task>()> create_task;
};

inline bool has_capability(const PluginDescriptor& d, std::string_view name) {
  for (const auto& c : d.capabilities)
    if (c == name) return true;
  return false;
}

// The C-layout prefix the loader reads before trusting anything else.
struct PluginHeader {
  uint32_t abi_version;
  uint32_t struct_size;
};

using PluginEntryFn = const PluginDescriptor* (*)();

}  // namespace equivbench

#define EQUIVBENCH_PLUGIN_ENTRY_SYMBOL "equivbench_plugin_entry"

// Declares the plugin's entry point; `make_descriptor` is an expression yielding a PluginDescriptor.
#define EQUIVBENCH_PLUGIN(make_descriptor)                                                       \
  extern "C" EQUIVBENCH_EXPORT const ::equivbench::PluginDescriptor* equivbench_plugin_entry() { \
    static const ::equivbench::PluginDescriptor descriptor = (make_descriptor);                  \
    return &descriptor;                                                                          \
  }
