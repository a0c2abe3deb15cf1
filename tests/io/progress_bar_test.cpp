// The progress line: count, rate and ETA; a resumed run's earlier work is in the count but not in
// the rate (a training resumed at step 10,000 is not 10,000 steps faster).
#include "pidloc/io/progress_bar.h"

#include <gtest/gtest.h>

namespace pidloc {
namespace {

TEST(ProgressBar, FormatShowsCountRateAndEta) {
  const std::string line = ProgressBar::format("eval", 25, 100, "frames", 5.0, "", 10);
  EXPECT_EQ(line, "eval  25/100 [==>       ] 5.0 frames/s elapsed 0:05 ETA 0:15");
}

TEST(ProgressBar, AResumedRunsRateCountsOnlyItsOwnWork) {
  const std::string line =
      ProgressBar::format("train", 900, 1000, "steps", 10.0, "loss 1.0", 10, 800);
  EXPECT_EQ(line, "train  900/1000 [=========>] 10.0 steps/s elapsed 0:10 ETA 0:10  loss 1.0");
}

}  // namespace
}  // namespace pidloc
