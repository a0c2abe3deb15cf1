#include "pidloc/frontend/training/trainer.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>

#include "pidloc/frontend/pidloc/internal/checkpoint.h"
#include "pidloc/frontend/training/frame_loader.h"
#include "pidloc/frontend/training/internal/data_parallel.h"
#include "pidloc/frontend/training/internal/losses.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/progress_bar.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9e3779b97f4a7c15ULL + b + 0x632be59bd9b4e019ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<std::size_t> epochOrder(std::size_t n, std::uint64_t seed, long long epoch) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(mix(seed, std::uint64_t(epoch)));
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

Pose2 trainingOffset(const PidlocDataConfig& d, std::uint64_t seed, long long epoch,
                     std::size_t k) {
  std::mt19937_64 rng(mix(mix(seed, std::uint64_t(epoch) + 0x51ed), k));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double a = u(rng), b = u(rng), c = u(rng);
  return {a * d.shift_x_m, b * d.shift_y_m, c * d.shift_yaw_deg * M_PI / 180.0};
}

// What every rank of a job must agree on: the network and its inputs (the fingerprint) and the
// settings that shape the optimisation. Threads and paths may differ between machines.
std::string trainingIdentity(const PidlocConfig& c) {
  const PidlocTrainConfig& t = c.train;
  return fmt::format(
      "{} batch={} lr={:.9g} clip={:.9g} yaw={:.9g} nll={:.9g} seed={} epochs={} "
      "jitter={:.9g} cache={} device={}",
      c.fingerprint(), t.batch_size, t.learning_rate, t.grad_clip, t.yaw_loss_weight, t.nll_weight,
      t.seed, t.epochs, t.colour_jitter, t.cache_frames,
      torch::Device(t.device).is_cuda() ? "cuda" : "cpu");
}

// The training split as a count and a hash of its frame names, so that two ranks reading
// different layouts (or the same layout at another revision) do not train together.
std::string splitIdentity(const CrossViewFrames& frames) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < frames.size(); ++i)
    h = mix(h, std::hash<std::string>{}(frames.entry(i).name()));
  return fmt::format("{} frames, names {:016x}", frames.size(), h);
}

}  // namespace

TrainSummary trainPidloc(const PidlocConfig& config, bool resume, const LaunchEnvironment& launch) {
  const PidlocTrainConfig& t = config.train;
  torch::set_num_threads(t.threads);
  if (config.data.root.empty())
    throw DataError(config.train.out, "", "data.root in the configuration");
  const CrossViewFrames frames(config.data.root, config.data.train_split, config.data);
  torch::Device device = net::parseDevice(t.device);
  if (device.is_cuda() && launch.distributed() && !device.has_index())
    device = torch::Device(torch::kCUDA, torch::DeviceIndex(launch.local_rank));

  // Step 1: join the job, and refuse to start if the ranks do not train the same thing.
  std::unique_ptr<net::DataParallelGroup> group;
  if (launch.distributed()) {
    group = std::make_unique<net::DataParallelGroup>(
        launch, device, std::chrono::milliseconds(std::int64_t(t.rank_timeout_s * 1000.0)));
    group->requireSameOnEveryRank("configuration", trainingIdentity(config));
    group->requireSameOnEveryRank("training split", splitIdentity(frames));
  }
  const bool leader = launch.rank == 0;  // the only rank that writes anything
  const int world = launch.world_size;
  const long long global_batch = (long long)t.batch_size * world;

  // Step 2: the model and the optimizer, from the seed or the checkpoint, equal on every rank.
  torch::manual_seed(t.seed);
  net::PidlocNet model(config);
  if (!config.network.pretrained.empty()) model->unet->loadVgg16(config.network.pretrained);
  model->to(device);
  model->train();
  if (!resume && !t.init_from.empty()) {
    const std::size_t copied = net::copyMatchingWeights(t.init_from, model, device);
    if (leader) {
      spdlog::info("{} of {} parameters initialised from {}", copied, model->parameters().size(),
                   t.init_from);
    }
  }
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(t.learning_rate));

  const fs::path out(t.out), last = fs::path(t.out) / "last.pt";
  if (leader) fs::create_directories(out);
  const long long steps_per_epoch = (long long)frames.size() / global_batch;
  if (steps_per_epoch == 0) {
    throw DataError(config.data.root, "",
                    fmt::format("at least one global batch of training frames (train.batch_size "
                                "{} x {} rank(s))",
                                t.batch_size, world),
                    std::to_string(frames.size()));
  }
  long long step = 0;
  if (resume) {
    const CheckpointInfo info = net::loadCheckpoint(last, config, model, &optimizer, device);
    // The samples seen carry over between world sizes. Checkpoints from before data-parallel
    // training count steps of one process, with the batch of the configuration they hold.
    long long samples = info.samples;
    if (samples == 0) {
      int then_batch = t.batch_size;
      try {
        then_batch = parsePidlocConfig(info.config_text, last.string()).train.batch_size;
      } catch (const DataError&) {
        // A configuration this version no longer reads: assume today's batch.
      }
      samples = info.step * then_batch;
    }
    step = samples / global_batch;
    if (leader)
      spdlog::info("resuming from {} after {} samples ({} rank(s) then, {} now): step {}, epoch {}",
                   last.string(), samples, info.world_size, world, step, step / steps_per_epoch);
  }
  if (group) {
    std::vector<torch::Tensor> state = model->parameters();
    for (const torch::Tensor& b : model->buffers()) state.push_back(b);
    group->broadcastFromRankZero(state);
  }
  const long long total = steps_per_epoch * t.epochs;
  TrainSummary summary;
  summary.checkpoint = last;
  summary.world_size = world;
  // A plain loss curve beside the checkpoints: the progress bar only keeps the latest value.
  std::ofstream log;
  std::optional<ProgressBar> bar;
  if (leader) {
    const bool new_log = !fs::exists(out / "train_log.csv");
    log.open(out / "train_log.csv", std::ios::app);
    if (new_log) log << "step,epoch,loss,samples_per_s,elapsed_s\n";
    bar.emplace("train", std::size_t(total), "steps");
    if (step > 0) bar->resumeAt(std::size_t(std::min(step, total)));
  }
  const auto progress = [&](long long at) {
    return TrainingProgress{at / steps_per_epoch, at, at * global_batch, world};
  };
  const auto start = std::chrono::steady_clock::now();
  long long samples = 0;
  double loss_sum = 0.0;
  int loss_count = 0;
  std::vector<std::size_t> order;
  long long order_epoch = -1;
  std::vector<std::shared_ptr<FrameSource>> cache(frames.size());
  const double max_shift = std::max(config.data.shift_x_m, config.data.shift_y_m);
  std::vector<char> unusable(frames.size(), 0);
  while (step < total) {
    const long long epoch = step / steps_per_epoch, in_epoch = step % steps_per_epoch;
    if (epoch != order_epoch) {
      order = epochOrder(frames.size(), t.seed, epoch);
      order_epoch = epoch;
    }
    // Step 3: this rank's shard of the global batch: samples rank*B .. rank*B + B - 1 of it.
    std::vector<PidlocFrame> batch_frames;
    for (int b = 0; b < t.batch_size; ++b) {
      const std::size_t k =
          std::size_t(in_epoch * global_batch + (long long)launch.rank * t.batch_size + b);
      const Pose2 offset = trainingOffset(config.data, t.seed, epoch, k);
      // A frame that cannot be a sample (no LiDAR point in the camera's view, a start whose tile
      // leaves the map) is named once and replaced by the next one in the epoch's order, so one
      // bad frame does not end an hour of training; a split with no usable frame is an error.
      PidlocFrame f;
      for (std::size_t tried = 0;; ++tried) {
        const std::size_t index = order[(k + tried) % order.size()];
        if (unusable[index]) continue;
        try {
          if (t.cache_frames) {
            // A frame's points are drawn from a seed of its own, so a cached source is the frame
            // that loading it again would give; only the start, and the tile cut around it,
            // change.
            if (!cache[index])
              cache[index] = std::make_shared<FrameSource>(frames.source(index, max_shift));
            f = frames.place(*cache[index], offset);  // jitterColours writes new images
          } else {
            f = frames.load(index, offset);
          }
          break;
        } catch (const DataError& e) {
          unusable[index] = 1;
          ++summary.skipped_frames;
          spdlog::warn("training skips {}: {}", frames.entry(index).name(), e.what());
          if (summary.skipped_frames == frames.size()) throw;
        }
      }
      jitterColours(f, t.colour_jitter, mix(mix(t.seed, std::uint64_t(epoch) + 0xc01), k));
      batch_frames.push_back(std::move(f));
    }
    // Step 4: the loss and its gradient, averaged over the ranks with the step's scalars.
    const net::FrameBatch batch = net::collate(batch_frames).to(device);
    optimizer.zero_grad();
    const net::PidlocOutput output = model->forward(batch);
    torch::Tensor loss = net::pidlocLoss(output, batch.ground_truth, t.yaw_loss_weight);
    if (model->covariance_head) {
      loss = loss + t.nll_weight * net::covarianceNll(output, batch.ground_truth, model->range);
    }
    loss.backward();
    double step_loss = loss.item<double>();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bool out_of_time = t.max_minutes > 0 && elapsed > t.max_minutes * 60.0;
    if (group) {
      // Every rank stops at the step the first of them runs out of time (its clock may differ).
      const std::vector<double> mean =
          group->averageGradients(model->parameters(), {step_loss, out_of_time ? 1.0 : 0.0}, step);
      step_loss = mean[0];
      out_of_time = mean[1] > 0.0;
    }
    // Step 5: the optimizer step, with the clipping the paper uses as the I branch's anti-windup.
    if (t.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), t.grad_clip);
    optimizer.step();
    ++step;
    samples += global_batch;
    summary.last_loss = step_loss;
    loss_sum += summary.last_loss;
    ++loss_count;
    summary.samples_per_second = double(samples) / std::max(elapsed, 1e-9);
    if (step % t.log_every == 0 || step == total) {
      if (leader) {
        bar->setStatus(fmt::format("loss {:.3f} {:.2f} samples/s", loss_sum / loss_count,
                                   summary.samples_per_second));
        log << step << ',' << epoch << ',' << loss_sum / loss_count << ','
            << summary.samples_per_second << ',' << elapsed << std::endl;
      }
      loss_sum = 0.0;
      loss_count = 0;
    }
    if (bar) bar->advance();
    const bool epoch_end = step % steps_per_epoch == 0;
    if (leader && (epoch_end || step % t.checkpoint_every == 0 || step == total || out_of_time)) {
      net::saveCheckpoint(last, config, model, &optimizer, progress(step));
    }
    if (out_of_time) {
      summary.stopped_by_budget = true;
      if (leader)
        spdlog::warn("train.max_minutes = {} reached at step {}; resume with --resume",
                     t.max_minutes, step);
      break;
    }
  }
  if (bar) bar->finish();
  if (leader) net::saveCheckpoint(out / "model.pt", config, model, nullptr, progress(step));
  summary.steps = step;
  summary.epochs_completed = step / steps_per_epoch;
  return summary;
}

std::vector<FrameError> evaluatePidlocFrames(const PidlocLocalizer& localizer, const fs::path& root,
                                             const std::string& split, std::size_t max_frames,
                                             const std::string& tiles) {
  return evaluatePidlocCascade({&localizer}, root, split, max_frames, tiles).errors;
}

CascadeEvaluation evaluatePidlocCascade(const std::vector<const PidlocLocalizer*>& stages,
                                        const fs::path& root, const std::string& split,
                                        std::size_t max_frames, const std::string& tiles,
                                        const StartSearch& search) {
  if (stages.empty()) throw std::invalid_argument("evaluatePidlocCascade: no stage");
  validate(search);
  // One reader per stage: each makes frames in its own model's input configuration.
  std::vector<std::unique_ptr<CrossViewFrames>> readers;
  for (const PidlocLocalizer* stage : stages) {
    PidlocDataConfig data = stage->config().data;
    if (!tiles.empty()) data.tiles = tiles;
    readers.push_back(std::make_unique<CrossViewFrames>(root, split, data));
  }
  // Offsets from the truth are the same in every tile frame (tiles are East-North, they differ
  // by a translation), so a pose found in one frame moves to the next as its offset.
  auto offsetOf = [](const Pose2& pose, const Pose2& truth) {
    return Pose2{pose.x - truth.x, pose.y - truth.y, wrapAngle(pose.yaw - truth.yaw)};
  };
  auto fromOffset = [](const Pose2& offset, const Pose2& truth) {
    return Pose2{truth.x + offset.x, truth.y + offset.y, wrapAngle(truth.yaw + offset.yaw)};
  };
  auto elapsedMs = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  const std::size_t n =
      max_frames > 0 ? std::min(max_frames, readers[0]->size()) : readers[0]->size();
  CascadeEvaluation result;
  ProgressBar bar("eval", n, "frames");
  for (std::size_t i = 0; i < n; ++i) {
    PidlocFrame f = readers[0]->load(i);
    const Pose2 start_offset = offsetOf(f.initial, f.ground_truth);
    double ms = 0;
    auto t0 = std::chrono::steady_clock::now();
    PidlocResult r = stages[0]->localize(f);
    ms += elapsedMs(t0);
    std::size_t first_unrun = 1;  // the next stage to run
    if (search.enabled()) {
      // The first stage from every start of the search, each on its own tile around its start
      // (as the given start's); a start whose tile would leave the map is not tried.
      StartSearchRecord record;
      record.frame = i;
      record.starts.push_back(start_offset);
      record.estimates.push_back(offsetOf(r.pose, f.ground_truth));
      std::vector<std::optional<Eigen::Matrix3d>> covariances{r.covariance};
      const std::vector<Pose2> starts = searchStarts(search, f.initial);
      for (std::size_t k = 1; k < starts.size(); ++k) {
        const Pose2 offset = offsetOf(starts[k], f.ground_truth);
        if (!readers[0]->mapCovers(i, offset)) continue;
        const PidlocFrame from_k = readers[0]->load(i, offset);
        t0 = std::chrono::steady_clock::now();
        const PidlocResult from_k_result = stages[0]->localize(from_k);
        ms += elapsedMs(t0);
        record.starts.push_back(offset);
        record.estimates.push_back(offsetOf(from_k_result.pose, from_k.ground_truth));
        covariances.push_back(from_k_result.covariance);
      }
      const bool verify = search.candidates > 1 && stages.size() > 1;
      // The most agreed place first (mostAgreedEstimate's), then, to verify, the others.
      const std::vector<SearchChoice> places = distinctCandidates(
          record.estimates, search.agree_m, search.distinct_m, verify ? search.candidates : 1);
      record.choice = places.front();
      r.pose = fromOffset(record.estimates[record.choice.index], f.ground_truth);
      r.covariance = covariances[record.choice.index];
      if (verify) {
        // Verification: the second stage from each candidate place, on its own tile there; a
        // place whose tile would leave the map is not a candidate.
        for (const SearchChoice& c : places) {
          if (!readers[1]->mapCovers(i, record.estimates[c.index])) continue;
          const PidlocFrame at_c = readers[1]->load(i, record.estimates[c.index]);
          t0 = std::chrono::steady_clock::now();
          const PidlocResult refined = stages[1]->localize(at_c);
          ms += elapsedMs(t0);
          record.candidates.push_back(
              SearchCandidate{c, offsetOf(refined.pose, at_c.ground_truth), refined.covariance});
        }
        if (!record.candidates.empty()) {
          record.verified = verifiedCandidate(record.candidates, search.covariance_weight);
          const SearchCandidate& winner = record.candidates[record.verified];
          record.choice = winner.choice;
          r.pose = fromOffset(winner.refined, f.ground_truth);
          r.covariance = winner.covariance;
          first_unrun = 2;
        }
      }
      result.searches.push_back(std::move(record));
    }
    for (std::size_t k = first_unrun; k < stages.size(); ++k) {
      const Pose2 estimate_offset = offsetOf(r.pose, f.ground_truth);
      if (!readers[k]->mapCovers(i, estimate_offset)) {
        ++result.stopped_off_map;
        break;
      }
      f = readers[k]->load(i, estimate_offset);
      t0 = std::chrono::steady_clock::now();
      r = stages[k]->localize(f);
      ms += elapsedMs(t0);
    }
    result.errors.push_back(frameError(r.pose, f.ground_truth, ms, r.covariance,
                                       fromOffset(start_offset, f.ground_truth)));
    bar.advance();
  }
  bar.finish();
  if (result.stopped_off_map > 0) {
    spdlog::warn(
        "{} of {} frames kept an earlier stage's estimate: the tile around it leaves "
        "the drive's map",
        result.stopped_off_map, n);
  }
  return result;
}

LocalizationMetrics evaluatePidloc(const PidlocLocalizer& localizer, const fs::path& root,
                                   const std::string& split, std::size_t max_frames) {
  return summarize(evaluatePidlocFrames(localizer, root, split, max_frames));
}

}  // namespace pidloc
