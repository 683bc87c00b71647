// What the backends share (backends/common/backend_kit.h): the gripper rule, grasp bookkeeping, the
// failure latch and the flap rules, each checked against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "backend_kit.h"

using namespace equivbench;
namespace kit = equivbench::backend_kit;

TEST(BackendKit, AGripperMovesAtItsVelocityAndStopsAtItsMinimumHeight) {
  const geo::Vec3 p = kit::gripper_after({0.1, 0.2, 0.05}, {1.0, -2.0, -1.0}, 0.01, 0.02);
  EXPECT_DOUBLE_EQ(p[0], 0.11);
  EXPECT_DOUBLE_EQ(p[1], 0.18);
  EXPECT_DOUBLE_EQ(p[2], 0.04);
  // 0.05 - 1.0 * 0.04 = 0.01 would be below the floor rule: held at 0.02
  EXPECT_DOUBLE_EQ(kit::gripper_after({0, 0, 0.05}, {0, 0, -1.0}, 0.04, 0.02)[2], 0.02);
}

TEST(BackendKit, GraspsPinOneNodePerGripperAndRefuseWhatDoesNotExist) {
  kit::Grasps g;
  g.reset(2, 0.005);
  EXPECT_EQ(g.nodes(), (std::vector<int32_t>{-1, -1}));
  EXPECT_TRUE(g.check_attach("eng", 1, 0, 440, 441));
  EXPECT_EQ(g.check_attach("eng", 2, 0, 0, 441).message, "eng: no gripper 2");
  EXPECT_EQ(g.check_attach("eng", 0, 1, 0, 441).message, "eng: no cloth 1");
  EXPECT_EQ(g.check_attach("eng", 0, 0, 0, 0).message, "eng: no cloth 0");
  EXPECT_EQ(g.check_attach("eng", 0, 0, 441, 441).message, "eng: no cloth node 441");
  g.pin(1, 17, {0.0, 0.0, -0.01});
  EXPECT_EQ(g.held(1), 17);
  const geo::Vec3 target = g.pinned_target(1, {1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(target[2], 2.99);
  // lowered so far that the node would enter the floor: it stays on it, one margin up, and slides along
  const geo::Vec3 on_floor = g.pinned_target(1, {1.0, 2.0, 0.01});
  EXPECT_DOUBLE_EQ(on_floor[0], 1.0);
  EXPECT_DOUBLE_EQ(on_floor[1], 2.0);
  EXPECT_DOUBLE_EQ(on_floor[2], 0.005);
  EXPECT_EQ(g.unpin(1), 17);
  EXPECT_EQ(g.unpin(1), -1);  // releasing an empty gripper changes nothing
  EXPECT_EQ(g.unpin(5), -1);
}

TEST(BackendKit, AHeldNodeIsKeptOffTheFloorOnlyWhereTheSceneHasOne) {
  SceneDesc s;
  s.cloths.resize(1);
  s.cloths[0].material = {{"margin", "0.007"}};
  const std::vector<ParamSpec> specs = {{"margin", ParamType::number, "0.005", "node radius"}};
  EXPECT_DOUBLE_EQ(kit::held_node_floor(s, specs), 0.007);
  s.cloths[0].material.clear();
  EXPECT_DOUBLE_EQ(kit::held_node_floor(s, specs), 0.005);  // the engine's default margin
  s.floor = false;
  EXPECT_EQ(kit::held_node_floor(s, specs), -std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(kit::held_node_position({0, 0, 0.01}, {0, 0, -0.015}, -1e300)[2], -0.005);
}

TEST(BackendKit, AWorldThatBlewUpIsNeverSteppedAgainAndSaysWhy) {
  kit::FailureLatch latch;
  EXPECT_TRUE(latch.guard("bullet"));
  EXPECT_TRUE(latch.trip(Status::success()));
  EXPECT_FALSE(latch.failed());
  EXPECT_FALSE(latch.trip(Status::error("cloth node 3 is not finite")));
  EXPECT_EQ(latch.guard("bullet").message,
            "bullet: this world blew up earlier (cloth node 3 is not finite) and is never stepped again");
  WorldState s;
  kit::Grasps g;
  g.reset(1, 0.005);
  kit::report({{0.5, 0.0, 0.1}}, g, latch, &s);
  EXPECT_TRUE(s.failed);
  EXPECT_EQ(s.failure, "cloth node 3 is not finite");
  EXPECT_EQ(s.gripper_positions, (std::vector<double>{0.5, 0.0, 0.1}));
  latch.reset();
  EXPECT_TRUE(latch.guard("bullet"));
}

TEST(BackendKit, TheFlapSpeedLimitKeepsTheAxisAndOnlyShortensFastSpins) {
  const geo::Vec3 slow = kit::limit_speed({3.0, 4.0, 0.0}, 40);
  EXPECT_DOUBLE_EQ(slow[0], 3.0);
  const geo::Vec3 fast = kit::limit_speed({0.0, 60.0, 80.0}, 40);  // 100 rad/s -> 40 along the same axis
  EXPECT_DOUBLE_EQ(fast[1], 24.0);
  EXPECT_DOUBLE_EQ(fast[2], 32.0);
  EXPECT_TRUE(kit::check_flap({0, 0, 0.1}, fast));
  EXPECT_FALSE(kit::check_flap({0, 0, NAN}, fast));
  EXPECT_FALSE(kit::check_flap({0, 0, 0.1}, {INFINITY, 0, 0}));
  EXPECT_FALSE(kit::check_flap({0, 0, 2e3}, {0, 0, 0}));
  EXPECT_FALSE(kit::check_joint_angles("ode", {0.1, 0.2}, 3));
  EXPECT_EQ(kit::check_joint_angles("ode", {0.1, 0.2}, 3).message, "ode: 2 angles for 3 hinges");
}

// The hinge-angle rule both rigid-body backends read flaps with (geometry.h): an engine may hand back
// either sign of a rotation's quaternion, and the angle must not depend on which.
TEST(BackendKit, AHingeAngleIsTheSameForEitherSignOfTheQuaternion) {
  const geo::Vec3 axis = {0.6, 0.8, 0};
  for (double yaw : {0.0, 2.0, 4.0, 5.5})
    for (double q : {0.0, 0.3, geo::kPi / 2, 3.0, geo::kPi}) {
      const geo::Quat rest = geo::quat_axis_angle({0, 0, 1}, yaw);
      const geo::Quat turned = geo::quat_mul(geo::quat_axis_angle(axis, q), rest);
      const geo::Quat other_sign = {-turned[0], -turned[1], -turned[2], -turned[3]};
      EXPECT_NEAR(geo::hinge_angle(turned, rest, axis), q, 1e-12) << "yaw " << yaw;
      EXPECT_NEAR(geo::hinge_angle(other_sign, rest, axis), q, 1e-12) << "yaw " << yaw << ", the other sign";
    }
  // a little below the lower limit reads negative, not near 2 pi
  EXPECT_NEAR(geo::hinge_angle(geo::quat_axis_angle(axis, -0.01), {-1, 0, 0, 0}, axis), -0.01, 1e-12);
}
