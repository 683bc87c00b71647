// The checkpoint reader every LibTorch policy shares (load_policy_checkpoint): a configuration out of
// range, weights of another shape than the configuration builds, and non-finite weights are each refused
// with a message naming the file and the field, before any policy acts on them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <stdexcept>

#include "train.h"

using namespace equivbench;
using namespace equivbench::nn;
namespace fs = std::filesystem;

namespace {

struct Toy : torch::nn::Module {
  explicit Toy(int64_t width) { layer = register_module("layer", torch::nn::Linear(width, 3)); }
  torch::nn::Linear layer{nullptr};
};

std::shared_ptr<Toy> configure(const nlohmann::json& cfg) {
  config_scale(cfg, "v_ref");
  return std::make_shared<Toy>(config_size(cfg, "width", 1, kMaxWidth));
}

class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eb_checkpoint_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A checkpoint of a width-4 network whose stored configuration is `config`.
  std::string write(const std::string& name, const nlohmann::json& config, bool nan_weight = false) {
    Toy net(4);
    if (nan_weight) {
      torch::NoGradGuard no_grad;
      net.layer->weight[0][0] = std::nan("");
    }
    const std::string path = (dir_ / name).string();
    EXPECT_TRUE(save_checkpoint(path, net, config).ok);
    return path;
  }
  Status load(const std::string& path) {
    std::shared_ptr<Toy> net;
    nlohmann::json cfg;
    return load_policy_checkpoint<Toy>(path, "toy", configure, &net, &cfg);
  }

  fs::path dir_;
};

TEST_F(Checkpoint, AMatchingConfigurationLoads) {
  EXPECT_TRUE(load(write("ok.pt", {{"kind", "toy"}, {"width", 4}, {"v_ref", 0.1}})).ok);
}

TEST_F(Checkpoint, SizesOutOfRangeAreRefusedByName) {
  for (const nlohmann::json& width : {nlohmann::json(0), nlohmann::json(-3), nlohmann::json(1 << 20)}) {
    const std::string path = write("w.pt", {{"kind", "toy"}, {"width", width}, {"v_ref", 0.1}});
    const Status s = load(path);
    EXPECT_FALSE(s.ok) << width;
    EXPECT_NE(s.message.find(path + ": invalid configuration: width = " + width.dump() + " is outside [1, 4096]"),
              std::string::npos)
        << s.message;
  }
  const std::string text = write("t.pt", {{"kind", "toy"}, {"width", "4"}, {"v_ref", 0.1}});
  EXPECT_NE(load(text).message.find("width is \"4\", not an integer"), std::string::npos) << load(text).message;
  for (const nlohmann::json& v_ref : {nlohmann::json(0.0), nlohmann::json(-1.0), nlohmann::json("x")}) {
    const Status s = load(write("v.pt", {{"kind", "toy"}, {"width", 4}, {"v_ref", v_ref}}));
    EXPECT_NE(s.message.find("v_ref is " + v_ref.dump() + ", not a positive number"), std::string::npos) << s.message;
  }
}

// A size in a nested block ("head": {"h1": ...}) is named by its whole key, and a missing key or block
// is reported as missing, not as the JSON library's "key not found".
TEST(ConfigBlock, ErrorsNameTheWholeKeyOfANestedBlock) {
  const auto message = [](const nlohmann::json& cfg, const std::function<void(const ConfigBlock&)>& read) {
    try {
      read(ConfigBlock(cfg));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const nlohmann::json cfg = {{"head", {{"h1", 0}, {"h2", 16}, {"scale", -1.0}}}, {"width", 3}};
  EXPECT_EQ(message(cfg, [](const ConfigBlock& c) { config_size(c.block("head"), "h1", 1, 64); }),
            "head.h1 = 0 is outside [1, 64]");
  EXPECT_EQ(message(cfg, [](const ConfigBlock& c) { config_size(c.block("head"), "h3", 1, 64); }),
            "head.h3 is missing");
  EXPECT_EQ(message(cfg, [](const ConfigBlock& c) { config_scale(c.block("head"), "scale"); }),
            "head.scale is -1.0, not a positive number");
  EXPECT_EQ(message(cfg, [](const ConfigBlock& c) { c.block("encoder"); }), "encoder is missing");
  EXPECT_EQ(message(cfg, [](const ConfigBlock& c) { c.block("width"); }), "width is 3, not a block of keys");
  EXPECT_EQ(message(cfg,
                    [](const ConfigBlock& c) {
                      EXPECT_EQ(config_size(c.block("head"), "h2", 1, 64), 16);
                      EXPECT_EQ(config_size(c, "width", 1, 64), 3);
                    }),
            "no error");
}

TEST_F(Checkpoint, WeightsOfAnotherShapeThanTheConfigurationAreRefused) {
  // LibTorch's module load would quietly take the stored [3, 4] weight into a module built as [3, 5]
  const std::string path = write("shape.pt", {{"kind", "toy"}, {"width", 5}, {"v_ref", 0.1}});
  const Status s = load(path);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(path + ": the stored weights do not match the configuration: layer.weight is [3, 4], "
                                  "the configuration builds [3, 5]"),
            std::string::npos)
      << s.message;
}

TEST_F(Checkpoint, NonFiniteWeightsAreRefused) {
  const std::string path = write("nan.pt", {{"kind", "toy"}, {"width", 4}, {"v_ref", 0.1}}, true);
  const Status s = load(path);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(path + ": non-finite values in the stored weights (layer.weight)"), std::string::npos)
      << s.message;
}

TEST_F(Checkpoint, AnotherKindIsRefused) {
  const Status s = load(write("other.pt", {{"kind", "other"}, {"width", 4}, {"v_ref", 0.1}}));
  EXPECT_NE(s.message.find(": a checkpoint of kind 'other', expected 'toy'"), std::string::npos) << s.message;
}

}  // namespace
