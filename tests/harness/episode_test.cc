// The shared episode loop: grasp rules, action sanitising, blow-up handling.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "episode.h"
#include "plugin_loader.h"

using namespace equivbench;

namespace {

// A backend that records grasp calls over a fixed cloth.
class GraspSpy : public Backend {
 public:
  Status build(const SceneDesc&) override { return Status::success(); }
  Status advance(const std::vector<std::array<double, 3>>&, int) override { return Status::success(); }
  Status attach(int g, int, int node) override {
    attached.push_back({g, node});
    return Status::success();
  }
  Status release(int g) override {
    released.push_back(g);
    return Status::success();
  }
  void read_state(WorldState*) const override {}
  Status set_joint_angles(const std::vector<double>&) override { return Status::success(); }
  void triangles(TriangleSoup*) const override {}
  std::vector<std::pair<int, int>> attached;
  std::vector<int> released;
};

WorldState cloth_state() {
  WorldState s;
  // nodes on the x axis at 0, 0.1, 0.2, 0.3 and one duplicate of node 1 at index 4
  s.cloth_nodes = {{0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 0.3, 0, 0, 0.1, 0, 0}};
  s.gripper_positions = {0.11, 0, 0, 0.29, 0, 0};
  s.held_node = {-1, -1};
  return s;
}

TEST(GraspRule, ClosedGripperTakesTheNearestNodeWithTiesToTheLowestIndex) {
  GraspSpy b;
  WorldState s = cloth_state();
  ASSERT_TRUE(apply_grasp(b, s, {true, true}).ok);
  ASSERT_EQ(b.attached.size(), 2u);
  EXPECT_EQ(b.attached[0], std::make_pair(0, 1));  // node 1 and node 4 tie: the lower index wins
  EXPECT_EQ(b.attached[1], std::make_pair(1, 3));
}

TEST(GraspRule, NodeHeldByTheOtherGripperIsSkippedAndOpenGrippersRelease) {
  GraspSpy b;
  WorldState s = cloth_state();
  s.held_node = {-1, 1};
  ASSERT_TRUE(apply_grasp(b, s, {true, false}).ok);
  ASSERT_EQ(b.attached.size(), 1u);
  EXPECT_EQ(b.attached[0], std::make_pair(0, 4));  // node 1 is taken: its duplicate is next
  EXPECT_EQ(b.released, std::vector<int>{1});
}

TEST(GraspRule, NothingWithinTheRadiusMeansNoAttachment) {
  GraspSpy b;
  WorldState s = cloth_state();
  s.gripper_positions = {0, 0, 0.2, 5, 5, 5};  // 0.2 m above node 0: beyond 0.15 m
  ASSERT_TRUE(apply_grasp(b, s, {true, true}).ok);
  EXPECT_TRUE(b.attached.empty());
}

class FixtureEpisode : public ::testing::Test {
 protected:
  void SetUp() override {
    reg_.scan({FIXTURE_PLUGIN_DIR});
    task_ = reg_.find(PluginKind::task, "fixture_reach")->descriptor->create_task();
    backend_d_ = reg_.find(PluginKind::backend, "fixture_points")->descriptor;
    const EpisodeRequest req = EpisodeRequest::evaluation(0, "fixture_reach", "rot", 3);
    ASSERT_TRUE(task_->make_episode(req, &scene_).ok);
    std::string why;
    observer_ = make_observer(*backend_d_, &why);
    ASSERT_TRUE(observer_) << why;
  }
  PluginRegistry reg_;
  std::unique_ptr<Task> task_;
  const PluginDescriptor* backend_d_ = nullptr;
  EpisodeScene scene_;
  std::unique_ptr<Observer> observer_;
};

TEST_F(FixtureEpisode, ExpertReachesItsRewardAndEpisodesAreDeterministic) {
  auto run = [&] {
    auto backend = backend_d_->create_backend({});
    auto expert = task_->make_expert(scene_);
    return run_episode(*task_, *backend, *observer_, scene_,
                       [&](const Observation& o, Action* a) {
                         *a = expert->act(o);
                         return Status::success();
                       },
                       7, {});
  };
  EpisodeOutcome a = run(), b = run();
  EXPECT_TRUE(a.failure.empty()) << a.failure;
  EXPECT_GT(a.reward, 0.95);
  EXPECT_EQ(a.steps, scene_.horizon);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.final_state.gripper_positions, b.final_state.gripper_positions);
}

TEST_F(FixtureEpisode, NonFiniteActionsAreZeroedAndCounted) {
  auto backend = backend_d_->create_backend({});
  EpisodeOutcome o = run_episode(*task_, *backend, *observer_, scene_,
                                 [](const Observation&, Action* a) {
                                   const float nan = std::numeric_limits<float>::quiet_NaN();
                                   a->values = {nan, 0, 0, nan, 0, std::numeric_limits<float>::infinity(), 0, 0};
                                   return Status::success();
                                 },
                                 7, {});
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_EQ(o.nonfinite_actions, 3 * scene_.horizon);
  for (double v : o.final_state.gripper_positions) EXPECT_TRUE(std::isfinite(v));
}

// A depth camera's pixels without depth arrive as NaN points: the policy never sees them, the episode
// counts them, and a cloud of nothing else counts as empty.
TEST_F(FixtureEpisode, NonFinitePointsAreDroppedBeforeThePolicySeesThem) {
  struct WithHoles : Observer {
    Observer* inner;
    int nan_points;
    Status observe(const Backend& b, const EpisodeScene& s, Rng& rng, Observation* obs) override {
      Status st = inner->observe(b, s, rng, obs);
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (int i = 0; i < nan_points; ++i) obs->points.insert(obs->points.end(), {nan, 0.f, nan});
      return st;
    }
  } holes;
  holes.inner = observer_.get();
  holes.nan_points = 5;
  auto backend = backend_d_->create_backend({});
  int seen_nonfinite = 0;
  EpisodeOutcome o = run_episode(*task_, *backend, holes, scene_,
                                 [&](const Observation& ob, Action* a) {
                                   for (float v : ob.points) seen_nonfinite += !std::isfinite(v);
                                   a->values.assign(8, 0.f);
                                   return Status::success();
                                 },
                                 7, {});
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_EQ(seen_nonfinite, 0);
  EXPECT_EQ(o.dropped_points, 5 * scene_.horizon);
  std::vector<float> only_holes(3 * 20, std::numeric_limits<float>::infinity());
  EXPECT_EQ(drop_nonfinite_points(&only_holes), 20);
  EXPECT_TRUE(only_holes.empty());
}

TEST_F(FixtureEpisode, BlowUpEndsTheEpisodeWithAReasonAndZeroReward) {
  auto backend = backend_d_->create_backend({{"explode_after", "4"}});
  auto expert = task_->make_expert(scene_);
  EpisodeOutcome o = run_episode(*task_, *backend, *observer_, scene_,
                                 [&](const Observation& ob, Action* a) {
                                   *a = expert->act(ob);
                                   return Status::success();
                                 },
                                 7, {});
  EXPECT_EQ(o.steps, 5);
  EXPECT_EQ(o.reward, 0.0);
  EXPECT_NE(o.failure.find("physics_failure: fixture blow-up"), std::string::npos) << o.failure;
}

TEST_F(FixtureEpisode, PolicyErrorIsAValueNotAnException) {
  auto backend = backend_d_->create_backend({});
  EpisodeOutcome o = run_episode(*task_, *backend, *observer_, scene_,
                                 [](const Observation&, Action*) { return Status::error("no idea"); }, 7, {});
  EXPECT_EQ(o.failure, "policy_error: no idea");
}

}  // namespace
