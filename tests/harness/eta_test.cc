// The run's ETA (harness/eta.h): each source of a cell's time in its order of trust, by kind of cell and
// by stage, and the lower bound, naming the untimed stages, where nothing times a stage yet.
#include <gtest/gtest.h>

#include "eta.h"

using namespace equivbench;

namespace {

TEST(Eta, FinishedCellsOfThisRunTimeTheirStage) {
  EtaEstimator eta;
  eta.finished(Stage::train, 100);
  eta.finished(Stage::train, 300);
  eta.computed_earlier(Stage::train, 10);  // this run's own cells are trusted first
  const auto e = eta.remaining({Stage::train, Stage::train, Stage::train}, {}, 2);
  EXPECT_DOUBLE_EQ(e.seconds, 3 * 200.0 / 2);
  EXPECT_TRUE(e.untimed.empty());
  EXPECT_EQ(e.text(), "5m00s");
}

TEST(Eta, EarlierRunsTimeAStageThisRunHasNotFinished) {
  EtaEstimator eta;
  eta.computed_earlier(Stage::eval, 12);
  eta.computed_earlier(Stage::eval, 8);
  EXPECT_DOUBLE_EQ(eta.remaining({Stage::eval, Stage::eval}, {}, 1).seconds, 20.0);
}

TEST(Eta, ARunningCellIsTimedByItsOwnProgress) {
  EtaEstimator eta;
  eta.finished(Stage::train, 1000);  // the stage's mean says 1000 s, the cell's pace says 400 s in all
  const auto e = eta.remaining({}, {{Stage::train, 100, 0.25, ""}}, 1);
  EXPECT_DOUBLE_EQ(e.seconds, 300.0);
  // below 5 % a cell's own progress says too little: the stage's mean is used
  EXPECT_DOUBLE_EQ(eta.remaining({}, {{Stage::train, 10, 0.01, ""}}, 1).seconds, 990.0);
}

TEST(Eta, RunningCellsTimeTheirStageBeforeAnyFinishes) {
  EtaEstimator eta;
  // two train cells at 50 % after 60 s and 25 % after 30 s: 120 s each at that pace
  const std::vector<EtaEstimator::RunningCell> running = {{Stage::train, 60, 0.5, ""}, {Stage::train, 30, 0.25, ""}};
  const auto e = eta.remaining({Stage::train}, running, 1);
  EXPECT_DOUBLE_EQ(e.seconds, 60 + 90 + 120.0);
  EXPECT_TRUE(e.untimed.empty());
}

TEST(Eta, CellsOfTheirOwnKindTimeAPendingCellBeforeTheStage) {
  EtaEstimator eta;
  // earlier runs: cheap PointNet training cells and one EquivAct cell; this run: a PointNet cell
  for (int i = 0; i < 4; ++i) eta.computed_earlier({Stage::train, "pointnet_bc"}, 20);
  eta.computed_earlier({Stage::train, "equivact"}, 400);
  eta.finished({Stage::train, "pointnet_bc"}, 30);
  // an EquivAct cell is timed by the earlier EquivAct cell, not by this run's train stage (30 s)
  EXPECT_DOUBLE_EQ(eta.remaining({{Stage::train, "equivact"}}, {}, 1).seconds, 400.0);
  // a running EquivAct cell's pace is trusted before earlier runs' EquivAct cells
  const std::vector<EtaEstimator::RunningCell> running = {{Stage::train, 100, 0.2, "equivact"}};
  EXPECT_DOUBLE_EQ(eta.remaining({{Stage::train, "equivact"}}, running, 1).seconds, 400.0 + 500.0);
  // this run's finished cells of the kind come first of all
  eta.finished({Stage::train, "equivact"}, 350);
  EXPECT_DOUBLE_EQ(eta.remaining({{Stage::train, "equivact"}}, running, 1).seconds, 400.0 + 350.0);
  // a kind nothing has timed falls back to the stage: this run's finished train cells (30 and 350 s)
  EXPECT_DOUBLE_EQ(eta.remaining({{Stage::train, "pointcontrast_bc"}}, {}, 1).seconds, 190.0);
}

TEST(Eta, UntimedStagesMakeALowerBoundThatNamesThem) {
  EtaEstimator eta;
  eta.finished(Stage::pretrain, 60);
  const auto e = eta.remaining({Stage::pretrain, Stage::eval, Stage::train, Stage::eval}, {}, 1);
  EXPECT_DOUBLE_EQ(e.seconds, 60.0);
  EXPECT_EQ(e.untimed, (std::vector<Stage>{Stage::train, Stage::eval}));
  EXPECT_EQ(e.text(), "> 1m00s, untimed: train, eval");
  EXPECT_EQ(EtaEstimator().remaining({Stage::data}, {}, 2).text(), "?, untimed: data");
  EXPECT_EQ(EtaEstimator().remaining({}, {}, 2).text(), "0s");
}

}  // namespace
