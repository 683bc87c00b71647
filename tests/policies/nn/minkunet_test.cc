// The Res16UNet backbone (minkunet.h): the layout it builds has the weights MinkowskiEngine's has, every
// weight gets a gradient, and a translation of the cloud by whole coarsest voxels (16 voxels) leaves
// every point's feature unchanged, in training and in evaluation mode.
#include <gtest/gtest.h>

#include "minkunet.h"

using namespace equivbench::nn;
using torch::Tensor;

namespace {

// The weight count of a layout counted from MinkowskiEngine's Res16UNetBase, layer by layer: a
// convolution has offsets x in x out weights and its batch norm 2 x out.
int64_t expected_weights(const UNetLayout& l, int64_t in, int64_t out) {
  auto conv = [](int64_t offsets, int64_t a, int64_t b) { return offsets * a * b + 2 * b; };
  auto stage = [&](int s, int64_t* inplanes) {
    int64_t n = 0;
    for (int64_t b = 0; b < l.blocks[s]; ++b) {
      n += conv(27, *inplanes, l.planes[s]) + conv(27, l.planes[s], l.planes[s]);
      if (*inplanes != l.planes[s]) n += conv(1, *inplanes, l.planes[s]);
      *inplanes = l.planes[s];
    }
    return n;
  };
  int64_t n = conv(l.conv0_kernel * l.conv0_kernel * l.conv0_kernel, in, l.init_dim), inplanes = l.init_dim;
  for (int s = 0; s < 4; ++s) n += conv(8, inplanes, inplanes) + stage(s, &inplanes);
  const int64_t skip[4] = {l.planes[2], l.planes[1], l.planes[0], l.init_dim};
  for (int s = 4; s < 8; ++s) {
    n += conv(8, inplanes, l.planes[s]);
    inplanes = l.planes[s] + skip[s - 4];
    n += stage(s, &inplanes);
  }
  return n + inplanes * out + out;
}

TEST(MinkUNet, LayoutsHaveMinkowskiEnginesWeights) {
  for (const char* name : {"res16unet14a", "res16unet18a", "res16unet34c"}) {
    const auto layout = unet_layout(name);
    MinkUNet net(3, 32, layout);
    EXPECT_EQ(net->parameter_count(), expected_weights(layout, 3, 32)) << name;
  }
  // PointContrast's backbone is the large one
  EXPECT_GT(MinkUNet(3, 32, unet_layout("res16unet34c"))->parameter_count(), 30'000'000);
  EXPECT_EQ(unet_layout("res16unet14a", 4).planes[0], 8);
  EXPECT_THROW(unet_layout("res16unet99z"), std::invalid_argument);
}

// Points on a lattice of 1/1024 m, so that the shifts below are exact in floating point.
Tensor lattice_cloud(int64_t batch, int64_t n) {
  return (torch::randint(0, 1024, {batch, n, 3}, torch::kInt64).to(torch::kFloat32) + 0.5) / 1024;
}

Tensor point_features(MinkUNet& net, const Tensor& points) {
  const auto v = voxelise(points, 1.0 / 32);
  const auto x = voxel_mean(torch::ones({points.size(0) * points.size(1), 1}), v.point_voxel, v.voxels.size());
  return net->forward(x, unet_maps(v.voxels)).index_select(0, v.point_voxel);
}

TEST(MinkUNet, EveryWeightLearnsAndWholeCoarseVoxelShiftsChangeNoFeature) {
  torch::manual_seed(5);
  MinkUNet net(1, 8, unet_layout("res16unet14a", 8));
  const auto points = lattice_cloud(2, 400);
  const auto f = point_features(net, points);
  ASSERT_EQ(f.sizes(), (std::vector<int64_t>{800, 8}));
  f.pow(2).sum().backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().max().item<double>(), 0) << p.key();
  }
  // 16 voxels of 1/32 m is half a metre: shift by (1, -1, 2) of those
  const auto shift = torch::tensor({0.5f, -0.5f, 1.0f}).view({1, 1, 3});
  for (bool training : {true, false}) {
    net->train(training);
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::allclose(point_features(net, points), point_features(net, points + shift), 1e-5, 1e-6))
        << (training ? "training" : "evaluation");
  }
}

}  // namespace
