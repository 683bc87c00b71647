// Study-file errors name the file, the line and the key, and nothing runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plan.h"
#include "plugin_loader.h"
#include "study.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

class StudyFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    registry_ = new PluginRegistry();
    registry_->scan({FIXTURE_PLUGIN_DIR, MAIN_PLUGIN_DIR});
  }
  static void TearDownTestSuite() { delete registry_; }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eb_study_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    fs::copy_file(std::string(FIXTURE_DIR) + "/methods.yaml", dir_ / "methods.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "study.yaml") {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The problems reported for a study that must not load.
  std::vector<std::string> problems(const std::string& text) {
    const std::string path = write(text);
    try {
      load_study(path, registry_);
    } catch (const StudyError& e) {
      return e.problems();
    }
    ADD_FAILURE() << "study loaded but should not have:\n" << text;
    return {};
  }
  static bool any_contains(const std::vector<std::string>& v, const std::string& needle) {
    for (const auto& s : v)
      if (s.find(needle) != std::string::npos) return true;
    return false;
  }
  static std::string all(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += s + "\n";
    return out;
  }
  std::string file() const { return fs::canonical(dir_ / "study.yaml").string(); }

  static constexpr const char* kHeader =
      "study: t\nprofile: smoke\nbackend: fixture_points\nmethods_file: methods.yaml\n";
  static PluginRegistry* registry_;
  fs::path dir_;
};
PluginRegistry* StudyFiles::registry_ = nullptr;

TEST_F(StudyFiles, ValidStudyLoadsWithProfileValuesResolved) {
  const std::string path = write(std::string(kHeader) +
                                 "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n"
                                 "    setups: [original, rot]\n");
  Study s = load_study(path, registry_);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.profile, Profile::smoke);
  ASSERT_TRUE(s.methods.count("knn"));
  EXPECT_EQ(s.methods.at("knn").params.at("k"), "3");  // the smoke value of {smoke: 3, quick: 5, ...}
  EXPECT_TRUE(s.methods.count("oracle"));
  Plan plan = make_plan(s, *registry_);
  // data demos + data pretrain + train + 2 evals + 2 oracle evals
  EXPECT_EQ(plan.count(Stage::data), 2u);
  EXPECT_EQ(plan.count(Stage::train), 1u);
  EXPECT_EQ(plan.count(Stage::eval), 4u);
}

TEST_F(StudyFiles, UnknownKeyNamesFileLineAndKey) {
  auto p =
      problems(std::string(kHeader) + "episods: 3\n" +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":5: 'episods': unknown key")) << all(p);
}

TEST_F(StudyFiles, UnknownKeyInsideAnArtefactIsFound) {
  auto p = problems(std::string(kHeader) +
                    "artefacts:\n  - name: a\n    task: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":7: 'task': unknown key")) << all(p);
}

TEST_F(StudyFiles, WrongTypeNamesTheExpectedType) {
  auto p =
      problems(std::string(kHeader) + "seeds: zero\n" +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":5: 'seeds': expected a non-empty list")) << all(p);
}

TEST_F(StudyFiles, ReportSuccessThresholdIsARewardVideosABooleanAndUnknownReportKeysAreRefused) {
  const std::string artefacts =
      "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n";
  auto p = problems(std::string(kHeader) + "report: {success_threshold: 1.5}\n" + artefacts);
  EXPECT_TRUE(any_contains(p, file() + ":5: 'success_threshold': expected a reward in (0, 1]")) << all(p);
  p = problems(std::string(kHeader) + "report: {video: false}\n" + artefacts);
  EXPECT_TRUE(any_contains(p, "'video': unknown key")) << all(p);
  p = problems(std::string(kHeader) + "report: {videos: sometimes}\n" + artefacts);
  EXPECT_TRUE(any_contains(p, "'videos': expected true or false")) << all(p);
  const Study s =
      load_study(write(std::string(kHeader) + "report: {success_threshold: 0.75}\n" + artefacts), registry_);
  EXPECT_DOUBLE_EQ(s.report.success_threshold, 0.75);
}

TEST_F(StudyFiles, UnknownTaskMethodSetupAndBackendAreEachReported) {
  auto p = problems(
      "study: t\nprofile: smoke\nbackend: no_such_engine\nmethods_file: methods.yaml\n"
      "artefacts:\n  - name: a\n    tasks: [fixture_reach, no_such_task]\n"
      "    methods: [knn, no_such_method]\n    setups: [original, upside_down]\n");
  EXPECT_TRUE(any_contains(p, file() + ":3: 'backend': no backend plugin 'no_such_engine'")) << all(p);
  EXPECT_TRUE(any_contains(p, "'no_such_task': unknown task")) << all(p);
  EXPECT_TRUE(any_contains(p, "'no_such_method': unknown method")) << all(p);
  EXPECT_TRUE(any_contains(p, "'upside_down': task 'fixture_reach' has no evaluation setup")) << all(p);
}

// A claims block states tests over the artefact's own methods and setups, each with one threshold.
TEST_F(StudyFiles, ClaimsAreReadAndTheirMistakesNamed) {
  const std::string artefact =
      "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original, rot]\n"
      "    claims:\n      - id: '(x)'\n        statement: kNN holds under Rot\n        tests:\n";
  Study s = load_study(write(std::string(kHeader) + artefact +
                             "          - {change: knn, setup: rot, above: -0.1}\n"
                             "          - {mean: knn, setups: [original, rot], above: 0.5, what: kNN overall}\n"),
                       registry_);
  ASSERT_EQ(s.artefacts.at(0).claims.size(), 1u);
  const ClaimSpec& c = s.artefacts[0].claims[0];
  EXPECT_EQ(c.id, "(x)");
  ASSERT_EQ(c.tests.size(), 2u);
  EXPECT_EQ(c.tests[0].kind, ClaimTestSpec::Kind::change);
  EXPECT_EQ(c.tests[0].from, "original");
  EXPECT_TRUE(c.tests[0].above);
  EXPECT_DOUBLE_EQ(c.tests[0].threshold, -0.1);
  EXPECT_EQ(c.tests[1].setups, (std::vector<std::string>{"original", "rot"}));
  EXPECT_EQ(c.tests[1].what, "kNN overall");
  auto p = problems(std::string(kHeader) + artefact +
                    "          - {change: pointnet, setup: rot, above: -0.1}\n"  // line 14
                    "          - {mean: knn, setup: scale, above: 0.5, below: 0.9}\n"
                    "          - {paired: knn, setup: rot, below: 0}\n"
                    "          - {mean: knn, setup: rot, above: 0.5, sided: 1}\n");
  EXPECT_TRUE(any_contains(p, file() + ":14: 'change': 'pointnet' is not one of the artefact's methods (knn)"))
      << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":15: 'setup': 'scale' is not one of the artefact's setups")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":15: 'above': a test states exactly one threshold")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":16: 'minus': a paired test names the method it subtracts")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":17: 'sided': unknown key")) << all(p);
}

TEST_F(StudyFiles, TaskTheBackendCannotRunIsRefusedWithTheMissingCapability) {
  auto p = problems(
      std::string(kHeader) +
      "artefacts:\n  - name: a\n    tasks: [fixture_needs_cloth]\n    methods: [knn]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":3: 'fixture_needs_cloth': backend 'fixture_points' cannot run task "
                                       "'fixture_needs_cloth': it lacks the 'cloth' capability"))
      << all(p);
}

TEST_F(StudyFiles, UnknownPluginParameterNamesTheMethodsFileAndLine) {
  std::ofstream(dir_ / "methods.yaml") << "methods:\n  knn:\n    plugin: knn_bc\n    params:\n      kk: 3\n";
  auto p =
      problems(std::string(kHeader) +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n");
  const std::string methods = fs::canonical(dir_ / "methods.yaml").string();
  EXPECT_TRUE(any_contains(p, methods + ":5: 'kk': unknown parameter of plugin knn_bc")) << all(p);
}

TEST_F(StudyFiles, WrongParameterTypeIsReported) {
  auto p =
      problems(std::string(kHeader) + "method_overrides:\n  knn: {k: many}\n" +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":6: 'k': expected an integer, got 'many'")) << all(p);
}

TEST_F(StudyFiles, MissingPluginOfAMethodIsReported) {
  std::ofstream(dir_ / "methods.yaml") << "methods:\n  ghost:\n    plugin: not_installed\n";
  auto p =
      problems(std::string(kHeader) +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [ghost]\n    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, ":3: 'plugin': method 'ghost' needs policy plugin 'not_installed'")) << all(p);
}

TEST_F(StudyFiles, YamlSyntaxErrorNamesTheLine) {
  auto p = problems("study: t\nartefacts: [\n  - x\n");
  EXPECT_TRUE(any_contains(p, file() + ":")) << all(p);
  EXPECT_TRUE(any_contains(p, "YAML syntax error")) << all(p);
}

TEST_F(StudyFiles, DuplicateKeysAreErrorsNamingBothLines) {
  auto p =
      problems(std::string(kHeader) + "episodes: 3\nepisodes: 4\n" +
               "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    tasks: [fixture_reach]\n"
               "    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":6: 'episodes': duplicate key (first at line 5)")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":11: 'tasks': duplicate key (first at line 9)")) << all(p);
}

TEST_F(StudyFiles, IncludedStudiesContributeTheirArtefacts) {
  write(std::string(kHeader) +
            "artefacts:\n  - name: inner\n    tasks: [fixture_reach]\n    methods: [knn]\n"
            "    setups: [original]\n",
        "inner.yaml");
  const std::string path = write(std::string(kHeader) + "include: [inner.yaml]\n");
  Study s = load_study(path, registry_);
  ASSERT_EQ(s.artefacts.size(), 1u);
  EXPECT_EQ(s.artefacts[0].name, "inner");
}

TEST_F(StudyFiles, PlanKeysAreStableAndSharedWorkSharesAKey) {
  const std::string path = write(std::string(kHeader) +
                                 "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n"
                                 "    setups: [original]\n  - name: b\n    tasks: [fixture_reach]\n"
                                 "    methods: [knn]\n    setups: [original, rot]\n");
  Study s = load_study(path, registry_);
  Plan p1 = make_plan(s, *registry_), p2 = make_plan(s, *registry_);
  ASSERT_EQ(p1.cells.size(), p2.cells.size());
  for (size_t i = 0; i < p1.cells.size(); ++i) EXPECT_EQ(p1.cells[i].spec.key, p2.cells[i].spec.key);
  // two artefacts share data, training and the 'original' evaluations
  EXPECT_EQ(p1.count(Stage::train), 1u);
  EXPECT_EQ(p1.count(Stage::eval), 4u);  // knn x {original, rot} + oracle x {original, rot}
  for (const auto& c : p1.cells)
    for (const auto& in : c.spec.inputs) EXPECT_LT(p1.index.at(in), p1.index.at(c.spec.key)) << "inputs come first";
}

// An artefact of no method evaluates the experts alone: only oracle evaluation cells, no data or training;
// without the oracle it is refused, naming the artefact.
TEST_F(StudyFiles, AnArtefactOfTheExpertsAloneNeedsTheOracle) {
  const std::string artefact =
      "artefacts:\n  - name: experts\n    tasks: [fixture_reach]\n    methods: []\n"
      "    setups: [original, rot]\n";
  Study s = load_study(write(std::string(kHeader) + artefact), registry_);
  Plan plan = make_plan(s, *registry_);
  ASSERT_EQ(plan.cells.size(), 2u);
  for (const auto& c : plan.cells) {
    EXPECT_EQ(c.spec.stage, Stage::eval);
    EXPECT_TRUE(c.spec.oracle);
    EXPECT_TRUE(c.spec.inputs.empty());
  }
  auto p = problems(std::string(kHeader) + "oracle: false\n" + artefact);
  EXPECT_TRUE(any_contains(p, "artefact 'experts' names no method (and the study's oracle is off)")) << all(p);
}

// A study's variant is its base method with changed parameters: its own training cell, the base's
// data; bad variants are refused with file, line and key, like any other study error.
TEST_F(StudyFiles, VariantsChangeTheirBaseMethodAndAreChecked) {
  const std::string path = write(std::string(kHeader) +
                                 "data: {demo_length: horizon}\n"
                                 "variants:\n  knn7:\n    base: knn\n    label: kNN k=7\n    params: {k: 7}\n"
                                 "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn, knn7]\n"
                                 "    setups: [original]\n");
  Study s = load_study(path, registry_);
  ASSERT_TRUE(s.methods.count("knn7"));
  EXPECT_EQ(s.methods.at("knn7").plugin, "knn_bc");
  EXPECT_EQ(s.methods.at("knn7").label, "kNN k=7");
  EXPECT_EQ(s.methods.at("knn7").params.at("k"), "7");
  EXPECT_EQ(s.methods.at("knn7").params.at("horizon"), "20");  // the rest from the base
  EXPECT_EQ(s.methods.at("knn").params.at("k"), "3");          // the base is untouched
  EXPECT_TRUE(s.demos_to_horizon);
  Plan plan = make_plan(s, *registry_);
  EXPECT_EQ(plan.count(Stage::data), 2u);   // shared
  EXPECT_EQ(plan.count(Stage::train), 2u);  // one each

  auto p = problems(std::string(kHeader) +
                    "data: {demo_length: forever}\n"
                    "variants:\n  a: {base: no_such_method}\n  knn: {base: knn}\n  b: {params: {k: 2}}\n"
                    "  c: {base: knn, params: {kk: 2}}\n"
                    "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [a, knn, b, c]\n"
                    "    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":5: 'demo_length': expected sketch or horizon, got 'forever'")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":7: 'no_such_method': unknown method")) << all(p);
  EXPECT_TRUE(any_contains(p, "'knn': a variant may not reuse the name of a catalogue method")) << all(p);
  EXPECT_TRUE(any_contains(p, "'b': a variant needs 'base'")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":10: 'kk': unknown parameter of plugin knn_bc")) << all(p);
}

// A variant's eval_tasks_config evaluates the base method's trained policy in another world: its
// evaluation cells carry the study's task parameters with its own merged over them, and every other cell
// (data, training) is the base's. Bad entries are refused with file, line and key.
TEST_F(StudyFiles, AVariantsEvalTasksConfigChangesOnlyItsEvaluationCells) {
  Study s = load_study(write(std::string(kHeader) + "oracle: false\n" +
                             "tasks_config: {fixture_reach: {horizon: 12}}\n"
                             "variants:\n  knn_far:\n    base: knn\n"
                             "    eval_tasks_config: {fixture_reach: {standoff: 0.05}}\n"
                             "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn, knn_far]\n"
                             "    setups: [original]\n"),
                       registry_);
  ASSERT_TRUE(s.methods.count("knn_far"));
  EXPECT_EQ(s.methods.at("knn_far").eval_task_params.at("fixture_reach").at("standoff"), "0.05");
  EXPECT_TRUE(s.methods.at("knn").eval_task_params.empty());
  Plan plan = make_plan(s, *registry_);
  EXPECT_EQ(plan.count(Stage::data), 2u);
  EXPECT_EQ(plan.count(Stage::train), 1u) << "the variant's training cell is the base's";
  std::map<std::string, const Cell*> eval;
  for (const auto& c : plan.cells) {
    if (c.spec.stage == Stage::eval) eval[c.method] = &c;
    if (c.spec.stage == Stage::data) {
      EXPECT_EQ(c.spec.task_params.at("horizon"), "12");
      EXPECT_FALSE(c.spec.task_params.count("standoff")) << "data cells keep the study's task parameters";
    }
  }
  ASSERT_TRUE(eval.count("knn") && eval.count("knn_far"));
  EXPECT_EQ(eval["knn_far"]->spec.task_params.at("horizon"), "12");
  EXPECT_EQ(eval["knn_far"]->spec.task_params.at("standoff"), "0.05");
  EXPECT_FALSE(eval["knn"]->spec.task_params.count("standoff"));
  EXPECT_EQ(eval["knn_far"]->spec.inputs, eval["knn"]->spec.inputs) << "the same trained policy";
  EXPECT_NE(eval["knn_far"]->spec.key, eval["knn"]->spec.key);

  auto p = problems(std::string(kHeader) +
                    "variants:\n  b:\n    base: knn\n"
                    "    eval_tasks_config: {no_such_task: {horizon: 3}, fixture_reach: {standof: 0.05}}\n"
                    "  c:\n    base: knn\n    eval_tasks_config: {fixture_reach: {horizon: soon}}\n"
                    "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [b, c]\n"
                    "    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":8: 'no_such_task': eval_tasks_config names a task the study does not run"))
      << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":8: 'standof': unknown parameter of task fixture_reach")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":11: 'horizon'")) << all(p);
}

// A variant's pretrain_seed trains heads of every study seed on the encoder of one seed: its training
// cells read that pre-training cell (the base's own, shared) and keep their own seeds.
TEST_F(StudyFiles, AVariantsPretrainSeedPicksTheEncoderItsHeadsTrainOn) {
  Study s = load_study(write(std::string(kHeader) + "oracle: false\nseeds: [0, 1, 2]\n" +
                             "variants:\n  enc2: {base: faulty_ok, pretrain_seed: 2}\n"
                             "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [faulty_ok, enc2]\n"
                             "    setups: [original]\n"),
                       registry_);
  EXPECT_EQ(s.methods.at("enc2").pretrain_seed, 2);
  EXPECT_EQ(s.methods.at("faulty_ok").pretrain_seed, -1);
  Plan plan = make_plan(s, *registry_);
  EXPECT_EQ(plan.count(Stage::pretrain), 3u) << "the variant reads the base's pre-training cells";
  std::map<int, std::string> encoder_of_seed;  // pre-training cells by seed
  for (const auto& c : plan.cells)
    if (c.spec.stage == Stage::pretrain) encoder_of_seed[c.seed] = c.spec.key;
  ASSERT_EQ(encoder_of_seed.size(), 3u);
  int trained_on_2 = 0;
  for (const auto& c : plan.cells) {
    if (c.spec.stage != Stage::train) continue;
    const auto& in = c.spec.inputs;
    const bool on_2 = std::find(in.begin(), in.end(), encoder_of_seed[2]) != in.end();
    const bool on_own = std::find(in.begin(), in.end(), encoder_of_seed[c.seed]) != in.end();
    EXPECT_TRUE(on_own || on_2) << c.label();
    trained_on_2 += on_2;
  }
  // the base's three (one of them on encoder 2) and the variant's heads 0 and 1 on encoder 2 (its head 2
  // on encoder 2 is the base's cell)
  EXPECT_EQ(plan.count(Stage::train), 5u);
  EXPECT_EQ(trained_on_2, 3);

  auto p = problems(std::string(kHeader) +
                    "variants:\n  a: {base: knn, pretrain_seed: 1}\n  b: {base: faulty_ok, pretrain_seed: -1}\n"
                    "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [a, b]\n"
                    "    setups: [original]\n");
  EXPECT_TRUE(any_contains(p, file() + ":6: 'pretrain_seed': method 'knn' has no pre-training recipe")) << all(p);
  EXPECT_TRUE(any_contains(p, file() + ":7: 'pretrain_seed': expected a seed (an integer >= 0), got '-1'")) << all(p);
}

// A method's task_params and task_recipe_params change its cells in that task alone; a variant's own value
// of a key, and a study's method_overrides, replace the base's per-task values of that key too, so that a
// variant means the same change in every task. Per-task entries are checked like the method's own.
TEST_F(StudyFiles, PerTaskParametersChangeOnlyThatTasksCells) {
  std::ofstream(dir_ / "methods.yaml")
      << "methods:\n  timed:\n    plugin: fixture_faulty\n    recipe: fixture_recipe\n"
         "    params: {policy.steps: 40, step_ms: 20}\n    recipe_params: {pretrain.steps: 30, step_ms: 20}\n"
         "    task_params: {cloth_fold: {policy.steps: {smoke: 50, quick: 500}}}\n"
         "    task_recipe_params: {cloth_fold: {pretrain.steps: 60, step_ms: 10}, object_cover: {step_ms: 5}}\n";
  const std::string header = "study: t\nprofile: smoke\nbackend: bullet\nmethods_file: methods.yaml\noracle: false\n";
  Study s = load_study(
      write(header + "variants:\n  short:\n    base: timed\n    recipe_params: {pretrain.steps: 7}\n"
                     "method_overrides: {short: {policy.steps: 9}}\n"
                     "artefacts:\n  - name: a\n    tasks: [cloth_fold, box_close]\n    methods: [timed, short]\n"
                     "    setups: [original]\n"),
      registry_);
  const MethodDef& timed = s.methods.at("timed");
  EXPECT_EQ(timed.params_for("cloth_fold").at("policy.steps"), "50") << "resolved for the study's profile";
  EXPECT_EQ(timed.params_for("box_close").at("policy.steps"), "40");
  EXPECT_EQ(timed.recipe_params_for("cloth_fold").at("pretrain.steps"), "60");
  EXPECT_EQ(timed.recipe_params_for("cloth_fold").at("step_ms"), "10");
  EXPECT_EQ(timed.recipe_params_for("box_close").at("pretrain.steps"), "30");
  EXPECT_EQ(timed.recipe_params_for("object_cover").at("step_ms"), "5") << "a task the study does not run";
  const MethodDef& variant = s.methods.at("short");
  EXPECT_EQ(variant.recipe_params_for("cloth_fold").at("pretrain.steps"), "7") << "the variant's own value wins";
  EXPECT_EQ(variant.recipe_params_for("cloth_fold").at("step_ms"), "10") << "the base's other per-task values stay";
  EXPECT_EQ(variant.params_for("cloth_fold").at("policy.steps"), "9") << "method_overrides win too";

  Plan plan = make_plan(s, *registry_);
  std::map<std::pair<std::string, std::string>, ParamMap> pretrain, train;  // (task, method) -> params
  for (const auto& c : plan.cells) {
    if (c.spec.stage == Stage::pretrain) pretrain[{c.task, c.spec.params.at("pretrain.steps")}] = c.spec.params;
    if (c.spec.stage == Stage::train) train[{c.task, c.method}] = c.spec.params;
  }
  EXPECT_EQ(plan.count(Stage::pretrain), 4u);
  EXPECT_TRUE(pretrain.count({"cloth_fold", "60"}) && pretrain.count({"box_close", "30"}));
  EXPECT_TRUE(pretrain.count({"cloth_fold", "7"}) && pretrain.count({"box_close", "7"}));
  EXPECT_EQ((train[{"cloth_fold", "timed"}].at("policy.steps")), "50");
  EXPECT_EQ((train[{"box_close", "timed"}].at("policy.steps")), "40");
  EXPECT_EQ((train[{"box_close", "short"}].at("policy.steps")), "9");

  std::ofstream(dir_ / "methods.yaml")
      << "methods:\n  timed:\n    plugin: fixture_faulty\n    recipe: fixture_recipe\n"
         "    task_params: {no_such_task: {policy.steps: 5}, cloth_fold: {policy.stepz: 5}}\n"
         "    task_recipe_params: {cloth_fold: {pretrain.steps: many}}\n";
  auto p = problems(header +
                    "artefacts:\n  - name: a\n    tasks: [cloth_fold]\n    methods: [timed]\n"
                    "    setups: [original]\n");
  const std::string methods = fs::canonical(dir_ / "methods.yaml").string();
  EXPECT_TRUE(any_contains(p, methods + ":5: 'no_such_task': task_params names no task plugin")) << all(p);
  EXPECT_TRUE(any_contains(p, methods + ":5: 'policy.stepz': unknown parameter of plugin fixture_faulty")) << all(p);
  EXPECT_TRUE(any_contains(p, methods + ":6: 'pretrain.steps'")) << all(p);
}

// data.demo_noise and data.demo_views change only the demonstrations' cells (and those that read them),
// and only when they differ from the default; data.pretrain_backend must name a simulator.
TEST_F(StudyFiles, DemoNoiseViewsAndPretrainBackendAreCheckedAndKeyOnlyTheirCells) {
  const std::string art =
      "artefacts:\n  - name: a\n    tasks: [fixture_reach]\n    methods: [knn]\n    setups: [original]\n";
  auto keys = [&](const std::string& data) {
    Study s = load_study(write(std::string(kHeader) + data + art), registry_);
    std::map<std::string, std::string> k;
    for (const auto& c : make_plan(s, *registry_).cells)
      k[std::string(stage_name(c.spec.stage)) + "/" + c.kind] = c.spec.key;
    return k;
  };
  const auto shipped = keys("");
  EXPECT_EQ(keys("data: {demo_noise: 0.02}\n"), shipped) << "the default must keep every key";
  const auto noisy = keys("data: {demo_noise: 0.06}\n");
  EXPECT_NE(noisy.at("data/demos"), shipped.at("data/demos"));
  EXPECT_EQ(noisy.at("data/pretrain"), shipped.at("data/pretrain"))
      << "pre-training data does not depend on demo noise";
  EXPECT_EQ(keys("data: {demo_views: 1}\n"), shipped) << "one camera is the default";
  const auto views = keys("data: {demo_views: 4}\n");
  EXPECT_NE(views.at("data/demos"), shipped.at("data/demos"));
  EXPECT_EQ(views.at("data/pretrain"), shipped.at("data/pretrain"));
  auto p = problems(std::string(kHeader) + "data: {demo_noise: 2, demo_views: 13, pretrain_backend: no_such_engine}\n" +
                    art);
  EXPECT_TRUE(any_contains(p, "'demo_noise': expected a noise scale in [0, 0.5] m/s, got '2'")) << all(p);
  EXPECT_TRUE(any_contains(p, "'demo_views': expected 1 to 12 cameras, got 13")) << all(p);
  EXPECT_TRUE(any_contains(p, "'pretrain_backend': no backend plugin 'no_such_engine'")) << all(p);
}

}  // namespace

namespace {

// A study outside any tree that names no methods file still finds the catalogue (here: the source tree
// this binary was built from), and the candidates say where it looked.
TEST(DefaultMethodsFile, IsFoundForAStudyOutsideTheTree) {
  const std::string study = "/nonexistent/elsewhere/study.yaml";
  const std::string source = fs::weakly_canonical(fs::path(PROJECT_SOURCE_DIR) / "policies" / "methods.yaml").string();
  EXPECT_EQ(default_methods_file(study), source);
  const auto places = methods_file_candidates(study);
  ASSERT_EQ(places.size(), 3u);
  EXPECT_EQ(places[0], "/nonexistent/policies/methods.yaml");
  EXPECT_EQ(places[2], source);
}

}  // namespace
