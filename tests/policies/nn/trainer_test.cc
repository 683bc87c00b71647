// The Trainer every LibTorch policy trains with: a parameter group at a fraction of the learning rate
// moves by that fraction, and groups at scale 1 train exactly as one group does.
#include <gtest/gtest.h>

#include "train.h"

using namespace equivbench::nn;

namespace {

// Adam's first step moves each parameter by the learning rate times the sign of its gradient.
TEST(Trainer, AGroupAtAFractionOfTheLearningRateMovesByThatFraction) {
  auto fast = torch::zeros({4}, torch::requires_grad()), slow = torch::zeros({4}, torch::requires_grad());
  Trainer trainer(std::vector<ParamGroup>{{{fast}, 1.0}, {{slow}, 0.1}}, 1e-2, 100);
  const double lr0 = trainer.lr_at(0);
  ASSERT_TRUE(trainer.step((fast * torch::arange(1, 5)).sum() + (slow * torch::arange(1, 5)).sum()));
  EXPECT_TRUE(torch::allclose(fast.detach(), torch::full({4}, -lr0), 1e-5, 1e-9)) << fast;
  EXPECT_TRUE(torch::allclose(slow.detach(), torch::full({4}, -0.1 * lr0), 1e-5, 1e-10)) << slow;
}

// Adam's update is per parameter, so splitting parameters into groups at scale 1 changes nothing: each
// group's rate is the schedule's, applied to its own parameters.
TEST(Trainer, GroupsAtScaleOneTrainAsOneGroup) {
  torch::manual_seed(3);
  const auto x = torch::randn({16, 5}), y = torch::randn({16, 2});
  auto run = [&](bool split) {
    torch::manual_seed(7);
    torch::nn::Linear net(5, 2);
    std::vector<ParamGroup> groups;
    if (split)
      groups = {{{net->weight}, 1.0}, {{net->bias}, 1.0}};
    else
      groups = {{{net->weight, net->bias}, 1.0}};
    Trainer trainer(groups, 1e-2, 50);
    for (int i = 0; i < 50; ++i) trainer.step((net(x) - y).pow(2).mean());
    return torch::cat({net->weight.detach().flatten(), net->bias.detach()});
  };
  EXPECT_TRUE(torch::equal(run(true), run(false)));
}

}  // namespace
