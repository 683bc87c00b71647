// Study files: the YAML schema (docs/study-files.md), its validation, and the method catalogue
// (policies/methods.yaml). A Study is immutable once loaded; validation runs before anything runs.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "episode.h"
#include "equivbench/plugin.h"

namespace equivbench {

class PluginRegistry;

enum class Profile { smoke, quick, paper };
const char* profile_name(Profile p);
bool parse_profile(const std::string& text, Profile* p);

// Every problem found in a study or methods file, each "file:line: key: message".
class StudyError : public std::runtime_error {
 public:
  explicit StudyError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

struct MethodDef {
  std::string name;        // key in the methods file, e.g. "equivact"
  std::string label;       // as in the paper, e.g. "EquivAct"
  std::string plugin;      // policy plugin name
  std::string color;       // one colour per method in every figure
  std::string recipe;      // pre-training recipe of the same plugin ("" = none)
  ParamMap params;         // resolved for the study's profile
  ParamMap recipe_params;  // resolved for the study's profile
  // `task_params` / `task_recipe_params`: task -> parameters merged over params / recipe_params in that
  // task's cells, for a budget measured to suit one task (docs/study-files.md)
  std::map<std::string, ParamMap> task_params, task_recipe_params;
  // a variant's eval_tasks_config: task -> parameters merged over the study's tasks_config in its
  // evaluation cells only, so that it evaluates the base method's trained policies in another world
  std::map<std::string, ParamMap> eval_task_params;
  // a variant's pretrain_seed: the seed of the pre-training cell its training cells read, whatever their
  // own seed (-1: their own), so that heads of one seed can be trained on the encoder of another
  int pretrain_seed = -1;
  bool oracle = false;  // the task's scripted expert (no plugin)

  // the parameters of the method's training and evaluation cells, and of its pre-training cells, in `task`
  ParamMap params_for(const std::string& task) const;
  ParamMap recipe_params_for(const std::string& task) const;
  // a value meant for every task (a variant's, a study's override, the estimate's probe): it replaces the
  // per-task values of that key as well
  void set_param_everywhere(const std::string& key, const std::string& value);
  void set_recipe_param_everywhere(const std::string& key, const std::string& value);
};

// One test of a claim (docs/study-files.md, "Claims"), over the artefact's tasks:
//   mean:   the method's mean reward in `setups` is above / below the threshold;
//   change: the method's mean in setups[0] minus its mean in `from` (independent scenes);
//   paired: the method minus `other` on the same episodes of `setups` (paired).
struct ClaimTestSpec {
  enum class Kind { mean, change, paired };
  Kind kind = Kind::mean;
  std::string method, other;        // other: the method subtracted (paired)
  std::vector<std::string> setups;  // pooled over these (change: exactly one)
  std::string from = "original";    // change: the reference setup
  bool above = true;                // the claimed side of the threshold
  double threshold = 0;
  std::string what;  // the test's label in the report ("" = made from the fields)
};
// An estimate printed with a claim and not tested: per task, the setup where `method` falls furthest
// below `from`.
struct ClaimNoteSpec {
  std::string method, from;
  std::vector<std::string> tasks;
};
struct ClaimSpec {
  std::string id, statement;
  std::vector<ClaimTestSpec> tests;
  std::vector<ClaimNoteSpec> notes;
};

struct Artefact {
  std::string name;  // "fig5", "fig6", "table1", ...
  std::string title;
  std::string backend;  // resolved: the artefact's own, or the study's (--backend overrides both)
  std::vector<std::string> tasks, methods, setups;
  nlohmann::json paper;           // method -> task -> setup -> value reported in the paper (optional)
  std::vector<ClaimSpec> claims;  // what the paper says of it, tested against the run (optional)
};

struct Limits {
  std::map<std::string, double> cell_seconds;  // per stage
  double cell_memory_mb = 10240;
};

// How the report reads the rewards (docs/results.md).
struct ReportOptions {
  double success_threshold = kDemoMinReward;  // an episode succeeds at this final reward, as a demonstration does
  bool videos = true;                         // evaluation cells film their first and worst episode
};

struct Study {
  std::string file;  // absolute path
  std::string name;
  std::string title;
  Profile profile = Profile::quick;
  std::string backend;
  ParamMap backend_params;        // backend_config, checked against the backend plugin
  uint64_t seed = 0;              // study seed: episode seeds derive from it
  std::vector<int> seeds;         // training seeds
  int episodes = 0;               // per evaluation cell
  bool oracle = true;             // evaluate the task's expert as a reference row
  int demos = 0;                  // demonstrations per task
  bool demos_to_horizon = false;  // data.demo_length: horizon (record the expert's hold to T), else the sketch
  double demo_noise = kDemoExecutionNoise;         // data.demo_noise: m/s, scale of the demonstrations' execution noise
  int demo_views = 1;                              // data.demo_views: cameras recording each demonstration
  int pretrain = 0;                                // pre-training episodes (or samples, per task) per task
  std::map<std::string, std::string> demos_files;  // data.demos_files: task -> imported demonstrations (HDF5)
  std::string
      pretrain_backend;  // data.pretrain_backend: the simulator of the pre-training data ("" = the cells' backend)
  std::map<std::string, std::map<std::string, int>> data_per_task;  // task -> {demos|pretrain -> n}
  std::map<std::string, ParamMap> task_params;                      // task -> configuration
  Limits limits;
  ReportOptions report;
  std::vector<Artefact> artefacts;
  std::map<std::string, MethodDef> methods;  // every method named by an artefact, resolved
  std::string methods_file;

  std::vector<std::string> all_tasks() const;  // union over artefacts, in first-seen order
  int demos_for(const std::string& task) const;
  int pretrain_for(const std::string& task) const;
};

// Loads and validates a study. Throws StudyError listing every problem; `registry` supplies the
// plugins that tasks, methods and the backend name (nullptr skips plugin checks).
Study load_study(const std::string& path, const PluginRegistry* registry, const std::string& backend_override = "",
                 const std::string& profile_override = "");

// The default methods file for a study: the first of methods_file_candidates() that exists, else "".
std::string default_methods_file(const std::string& study_path);
// Where the default is looked for, in order: ../policies/methods.yaml beside the study, the install
// prefix's share/equivbench/methods.yaml, and the source tree the binary was built from.
std::vector<std::string> methods_file_candidates(const std::string& study_path);

}  // namespace equivbench
