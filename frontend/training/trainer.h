#pragma once
// Training and evaluation loops behind `pidloc train` and `pidloc eval`.
//
// Determinism: weights are initialised from train.seed; epoch e visits the training frames in
// an order shuffled by (seed, e); the initial-pose noise of the k-th visit of epoch e is drawn
// from (seed, e, k), whichever rank makes that visit. A resumed run therefore sees exactly the
// batches the uninterrupted run would have seen (data loading is single-threaded).

#include <filesystem>
#include <functional>
#include <string>

#include "pidloc/frontend/pidloc/localization_metrics.h"
#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/frontend/pidloc/start_search.h"
#include "pidloc/frontend/training/launch_environment.h"

namespace pidloc {

struct TrainSummary {
  long long steps = 0, epochs_completed = 0;
  double last_loss = 0.0;
  double samples_per_second = 0.0;
  bool stopped_by_budget = false;
  int world_size = 1;                // processes in the job; samples_per_second counts them all
  std::size_t skipped_frames = 0;    // frames that could not be a sample (named in the log)
  std::filesystem::path checkpoint;  // <out>/last.pt
};

// Trains on <data.root>/<data.train_split>_files.txt. Checkpoints go to <train.out>/last.pt
// every train.checkpoint_every steps and at every epoch end; the final weights also to
// <train.out>/model.pt, the loss curve to <train.out>/train_log.csv. With `resume`, continues from
// <train.out>/last.pt, which must come from the same configuration (fingerprint). Shows a progress
// bar on stderr.
//
// Data-parallel when `launch` has more than one rank (internal/data_parallel.h): each rank
// trains on train.batch_size samples of a global batch of WORLD_SIZE x train.batch_size, the
// samples one process with that global batch would draw, so the weights follow the same path up
// to rounding. Only rank 0 writes (checkpoints, the log, the progress bar). A checkpoint counts
// the samples seen, so --resume continues at any world size.
TrainSummary trainPidloc(const PidlocConfig& config, bool resume,
                         const LaunchEnvironment& launch = {});

// Runs the localizer on every frame of `root`/<split>_files.txt with the split's perturbations,
// with tiles cut as `tiles` says (data.tiles: around-start | ground-truth; empty: the model's).
std::vector<FrameError> evaluatePidlocFrames(const PidlocLocalizer& localizer,
                                             const std::filesystem::path& root,
                                             const std::string& split, std::size_t max_frames = 0,
                                             const std::string& tiles = "");
// A single-frame cascade: the first stage starts from the split's perturbation, every later one
// from the stage before's estimate, with its frame made again around that estimate (under
// around-start a new tile is cut there, as `pidloc run` cuts one around a prediction), in its
// own data configuration (input sizes, points). Nothing but the estimate passes between stages,
// so no stage sees the truth. Each frame's error is the last stage's run, its start the first
// stage's, its latency the sum of the stages' network times. An estimate whose tile would leave
// the drive's map ends its frame's cascade there, as a run could cut no tile around it; those
// frames are counted. One stage is evaluatePidlocFrames.
//
// With `search` (start_search.h) the first stage runs from every start of the search around the
// split's start and the estimate most others agree with goes on; each frame's search is kept
// (starts and estimates as offsets from the truth, for the diagnostics of pidloc eval --plot).
// With search.candidates > 1 and a second stage, that stage runs from each candidate place
// (start_search.h) and the one scoring best on votes and its covariance goes on
// (verifiedCandidate).
struct StartSearchRecord {
  std::size_t frame = 0;
  std::vector<Pose2> starts;     // those tried (not one whose tile leaves the map), as offsets
                                 // from the truth; the split's start first
  std::vector<Pose2> estimates;  // the first stage's from each, the same way
  SearchChoice choice;
  std::vector<SearchCandidate> candidates;  // verified ones (none without verification)
  std::size_t verified = 0;                 // the winner among them
};
struct CascadeEvaluation {
  std::vector<FrameError> errors;
  std::size_t stopped_off_map = 0;          // frames whose cascade ended early: no tile to cut
  std::vector<StartSearchRecord> searches;  // one per frame with a search, else none
};
CascadeEvaluation evaluatePidlocCascade(const std::vector<const PidlocLocalizer*>& stages,
                                        const std::filesystem::path& root, const std::string& split,
                                        std::size_t max_frames = 0, const std::string& tiles = "",
                                        const StartSearch& search = {});
LocalizationMetrics evaluatePidloc(const PidlocLocalizer& localizer,
                                   const std::filesystem::path& root, const std::string& split,
                                   std::size_t max_frames = 0);

}  // namespace pidloc
