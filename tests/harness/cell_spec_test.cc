// The typed cell spec: the keyed document keeps its frozen shape (a changed shape re-keys every cache),
// and cell.json round-trips through the child process's reader.
#include <gtest/gtest.h>

#include "cell_spec.h"

namespace {

using namespace equivbench;

CellSpec eval_spec() {
  CellSpec s;
  s.stage = Stage::eval;
  s.inputs = {"0123456789abcdef0123456789abcdef"};
  s.task = {"cloth_fold", "1.0.0"};
  s.backend = {"bullet", "1.1.0"};
  s.study_seed = 7;
  s.setup = "rot";
  s.episodes = 10;
  s.policy = {"equivact", "2.0.0"};
  s.params = {{"policy.steps", "3000"}};
  s.seed = 2;
  s.method = "equivact";
  return s;
}

TEST(CellSpec, KeyedDocumentsKeepTheirShapeAndTheirKeys) {
  const CellSpec eval = eval_spec();
  EXPECT_EQ(eval.keyed_document().dump(),
            R"({"backend":{"name":"bullet","version":"1.1.0"},"backend_params":{},"episode_record":2,"episodes":10,)"
            R"("inputs":["0123456789abcdef0123456789abcdef"],"method":"equivact","params":{"policy.steps":"3000"},)"
            R"("policy":{"name":"equivact","version":"2.0.0"},"seed":2,"setup":"rot","stage":"eval","study_seed":7,)"
            R"("task":{"name":"cloth_fold","version":"1.0.0"},"task_params":{}})");
  EXPECT_EQ(eval.content_key(), content_key(eval.keyed_document()));
  // pretrain and train cells name the task by name only (their inputs key the rest)
  CellSpec train = eval;
  train.stage = Stage::train;
  EXPECT_EQ(train.keyed_document().at("task"), "cloth_fold");
  EXPECT_FALSE(train.keyed_document().contains("method")) << "two names of one training share its cell";
  // defaults of data cells are not written, so adding an option leaves the old keys alone
  CellSpec data;
  data.stage = Stage::data;
  data.kind = "demos";
  data.count = 20;
  EXPECT_FALSE(data.keyed_document().contains("demo_noise"));
  EXPECT_FALSE(data.keyed_document().contains("demo_length"));
  data.demo_noise = 0.06;
  EXPECT_EQ(data.keyed_document().at("demo_noise"), 0.06);
  EXPECT_NE(data.content_key(), CellSpec{}.content_key());
}

TEST(CellSpec, CellJsonRoundTripsAndAMissingFieldIsNamed) {
  CellRun run;
  run.spec = eval_spec();
  run.spec.key = run.spec.content_key();
  run.work_dir = "/r/cache/eval/k.partial";
  run.final_dir = "/r/cache/eval/k";
  run.input_cells.push_back({"abc", Stage::train, "", "/r/cache/train/abc", {{"checkpoint", "policy.pt"}}});
  run.plugin_files = {{"task", "/lib/task_cloth_fold.so"}};
  run.threads = 2;
  run.videos = true;
  const CellRun back = run_from_document(to_document(run));
  EXPECT_EQ(to_document(back), to_document(run));
  EXPECT_EQ(back.spec.content_key(), run.spec.key) << "a stored spec re-computes its own key";
  EXPECT_EQ(back.input_output(Stage::train, "", "checkpoint"), "/r/cache/train/abc/policy.pt");
  EXPECT_EQ(back.input_output(Stage::pretrain, "", "checkpoint"), "") << "no such input";
  EXPECT_THROW(back.input_output(Stage::train, "", "dataset"), std::runtime_error);
  nlohmann::json bad = to_document(run);
  bad.erase("work_dir");
  try {
    run_from_document(bad);
    FAIL() << "a cell.json without work_dir was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("work_dir"), std::string::npos) << e.what();
  }
  bad = to_document(run);
  bad["params"]["policy.steps"] = 3000;  // a number where every parameter is text
  EXPECT_THROW(run_from_document(bad), std::runtime_error);
}

}  // namespace
