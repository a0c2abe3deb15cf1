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

// One training run, as named steps: join the job, build the model (from the seed, a warm start
// or the checkpoint), then per step draw this rank's shard of the global batch, take the loss
// and its gradient (averaged over the ranks), step the optimizer, and keep the books.
class TrainingRun {
 public:
  TrainingRun(const PidlocConfig& config, const LaunchEnvironment& launch)
      : config_(config),
        t_(config.train),
        launch_(launch),
        frames_(checkedRoot(config), config.data.train_split, config.data),
        device_(deviceFor(t_, launch)),
        leader_(launch.rank == 0),
        global_batch_((long long)t_.batch_size * launch.world_size),
        out_(t_.out),
        last_(out_ / "last.pt"),
        cache_(frames_.size()),
        unusable_(frames_.size(), 0) {}

  TrainSummary train(bool resume) {
    joinJob();
    buildModel(resume);
    long long step = resume ? resumedStep() : 0;
    if (group_) group_->broadcastFromRankZero(modelState());
    const long long total = steps_per_epoch_ * t_.epochs;
    summary_.checkpoint = last_;
    summary_.world_size = launch_.world_size;
    openBooks(step, total);
    const auto start = std::chrono::steady_clock::now();
    long long samples = 0;
    while (step < total) {
      const std::vector<PidlocFrame> shard = drawShard(step);
      double step_loss = lossAndGradient(shard);
      const double elapsed = secondsSince(start);
      bool out_of_time = t_.max_minutes > 0 && elapsed > t_.max_minutes * 60.0;
      if (group_) {
        // Every rank stops at the step the first of them runs out of time (its clock may differ).
        const std::vector<double> mean = group_->averageGradients(
            model_->parameters(), {step_loss, out_of_time ? 1.0 : 0.0}, step);
        step_loss = mean[0];
        out_of_time = mean[1] > 0.0;
      }
      // The clipping the paper uses as the I branch's anti-windup.
      if (t_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model_->parameters(), t_.grad_clip);
      optimizer_->step();
      ++step;
      samples += global_batch_;
      summary_.samples_per_second = double(samples) / std::max(elapsed, 1e-9);
      keepBooks(step, total, step_loss, elapsed, out_of_time);
      if (out_of_time) {
        summary_.stopped_by_budget = true;
        if (leader_)
          spdlog::warn("train.max_minutes = {} reached at step {}; resume with --resume",
                       t_.max_minutes, step);
        break;
      }
    }
    if (bar_) bar_->finish();
    if (leader_) net::saveCheckpoint(out_ / "model.pt", config_, model_, nullptr, progress(step));
    summary_.steps = step;
    summary_.epochs_completed = step / steps_per_epoch_;
    return summary_;
  }

 private:
  static const std::string& checkedRoot(const PidlocConfig& config) {
    if (config.data.root.empty())
      throw DataError(config.train.out, "", "data.root in the configuration");
    return config.data.root;
  }
  static torch::Device deviceFor(const PidlocTrainConfig& t, const LaunchEnvironment& launch) {
    torch::set_num_threads(t.threads);
    torch::Device device = net::parseDevice(t.device);
    if (device.is_cuda() && launch.distributed() && !device.has_index())
      device = torch::Device(torch::kCUDA, torch::DeviceIndex(launch.local_rank));
    return device;
  }
  static double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  TrainingProgress progress(long long at) const {
    return TrainingProgress{at / steps_per_epoch_, at, at * global_batch_, launch_.world_size};
  }
  std::vector<torch::Tensor> modelState() const {
    std::vector<torch::Tensor> state = model_->parameters();
    for (const torch::Tensor& b : model_->buffers()) state.push_back(b);
    return state;
  }

  // Joins the job, and refuses to start if the ranks do not train the same thing.
  void joinJob() {
    if (!launch_.distributed()) return;
    group_ = std::make_unique<net::DataParallelGroup>(
        launch_, device_, std::chrono::milliseconds(std::int64_t(t_.rank_timeout_s * 1000.0)));
    group_->requireSameOnEveryRank("configuration", trainingIdentity(config_));
    group_->requireSameOnEveryRank("training split", splitIdentity(frames_));
  }

  // The model and the optimizer from the seed (or a warm start), equal on every rank.
  void buildModel(bool resume) {
    torch::manual_seed(t_.seed);
    model_ = net::PidlocNet(config_);
    if (!config_.network.pretrained.empty()) model_->unet->loadVgg16(config_.network.pretrained);
    model_->to(device_);
    model_->train();
    if (!resume && !t_.init_from.empty()) {
      const std::size_t copied = net::copyMatchingWeights(t_.init_from, model_, device_);
      if (leader_) {
        spdlog::info("{} of {} parameters initialised from {}", copied, model_->parameters().size(),
                     t_.init_from);
      }
    }
    optimizer_ = std::make_unique<torch::optim::Adam>(model_->parameters(),
                                                      torch::optim::AdamOptions(t_.learning_rate));
    if (leader_) fs::create_directories(out_);
    steps_per_epoch_ = (long long)frames_.size() / global_batch_;
    if (steps_per_epoch_ == 0) {
      throw DataError(config_.data.root, "",
                      fmt::format("at least one global batch of training frames (train.batch_size "
                                  "{} x {} rank(s))",
                                  t_.batch_size, launch_.world_size),
                      std::to_string(frames_.size()));
    }
  }

  // The step to resume at from last.pt: the samples seen carry over between world sizes.
  long long resumedStep() {
    const CheckpointInfo info =
        net::loadCheckpoint(last_, config_, model_, optimizer_.get(), device_);
    // Checkpoints from before data-parallel training count steps of one process, with the batch
    // of the configuration they hold.
    long long samples = info.samples;
    if (samples == 0) {
      int then_batch = t_.batch_size;
      try {
        then_batch = parsePidlocConfig(info.config_text, last_.string()).train.batch_size;
      } catch (const DataError&) {
        // A configuration this code cannot read: assume this configuration's batch.
      }
      samples = info.step * then_batch;
    }
    const long long step = samples / global_batch_;
    if (leader_)
      spdlog::info("resuming from {} after {} samples ({} rank(s) then, {} now): step {}, epoch {}",
                   last_.string(), samples, info.world_size, launch_.world_size, step,
                   step / steps_per_epoch_);
    return step;
  }

  // A plain loss curve beside the checkpoints (the progress bar keeps only the latest value).
  void openBooks(long long step, long long total) {
    if (!leader_) return;
    const bool new_log = !fs::exists(out_ / "train_log.csv");
    log_.open(out_ / "train_log.csv", std::ios::app);
    if (new_log) log_ << "step,epoch,loss,samples_per_s,elapsed_s\n";
    bar_.emplace("train", std::size_t(total), "steps");
    if (step > 0) bar_->resumeAt(std::size_t(std::min(step, total)));
  }

  // This rank's shard of the global batch at `step`: samples rank*B .. rank*B + B - 1 of it.
  std::vector<PidlocFrame> drawShard(long long step) {
    const long long epoch = step / steps_per_epoch_, in_epoch = step % steps_per_epoch_;
    if (epoch != order_epoch_) {
      order_ = epochOrder(frames_.size(), t_.seed, epoch);
      order_epoch_ = epoch;
    }
    std::vector<PidlocFrame> shard;
    for (int b = 0; b < t_.batch_size; ++b) {
      const std::size_t k =
          std::size_t(in_epoch * global_batch_ + (long long)launch_.rank * t_.batch_size + b);
      PidlocFrame f = sample(k, trainingOffset(config_.data, t_.seed, epoch, k));
      jitterColours(f, t_.colour_jitter, mix(mix(t_.seed, std::uint64_t(epoch) + 0xc01), k));
      shard.push_back(std::move(f));
    }
    return shard;
  }

  // Sample k of the epoch's order from `offset`. A frame that cannot be a sample (no LiDAR point
  // in the camera's view, a start whose tile leaves the map) is named once and replaced by the
  // next one in the order, so one bad frame does not end an hour of training; a split with no
  // usable frame is an error.
  PidlocFrame sample(std::size_t k, const Pose2& offset) {
    for (std::size_t tried = 0;; ++tried) {
      const std::size_t index = order_[(k + tried) % order_.size()];
      if (unusable_[index]) continue;
      try {
        if (!t_.cache_frames) return frames_.load(index, offset);
        // A frame's points are drawn from a seed of its own, so a cached source is the frame that
        // loading it again would give; only the start, and the tile cut around it, change.
        if (!cache_[index]) {
          const double max_shift = std::max(config_.data.shift_x_m, config_.data.shift_y_m);
          cache_[index] = std::make_shared<FrameSource>(frames_.source(index, max_shift));
        }
        return frames_.place(*cache_[index], offset);  // jitterColours writes new images
      } catch (const DataError& e) {
        unusable_[index] = 1;
        ++summary_.skipped_frames;
        spdlog::warn("training skips {}: {}", frames_.entry(index).name(), e.what());
        if (summary_.skipped_frames == frames_.size()) throw;
      }
    }
  }

  // The shard's loss; its gradient is left in the parameters.
  double lossAndGradient(const std::vector<PidlocFrame>& shard) {
    const net::FrameBatch batch = net::collate(shard).to(device_);
    optimizer_->zero_grad();
    const net::PidlocOutput output = model_->forward(batch);
    torch::Tensor loss = net::pidlocLoss(output, batch.ground_truth, t_.yaw_loss_weight);
    if (model_->covariance_head) {
      loss = loss + t_.nll_weight * net::covarianceNll(output, batch.ground_truth, model_->range);
    }
    loss.backward();
    return loss.item<double>();
  }

  // The loss curve every log_every steps, the progress bar, and last.pt at every epoch end,
  // every checkpoint_every steps, at the end and when the time budget is spent.
  void keepBooks(long long step, long long total, double step_loss, double elapsed,
                 bool out_of_time) {
    summary_.last_loss = step_loss;
    loss_sum_ += step_loss;
    ++loss_count_;
    if (step % t_.log_every == 0 || step == total) {
      if (leader_) {
        bar_->setStatus(fmt::format("loss {:.3f} {:.2f} samples/s", loss_sum_ / loss_count_,
                                    summary_.samples_per_second));
        log_ << step << ',' << step_epoch(step) << ',' << loss_sum_ / loss_count_ << ','
             << summary_.samples_per_second << ',' << elapsed << std::endl;
      }
      loss_sum_ = 0.0;
      loss_count_ = 0;
    }
    if (bar_) bar_->advance();
    const bool epoch_end = step % steps_per_epoch_ == 0;
    if (leader_ && (epoch_end || step % t_.checkpoint_every == 0 || step == total || out_of_time)) {
      net::saveCheckpoint(last_, config_, model_, optimizer_.get(), progress(step));
    }
  }
  // The epoch the step just taken (step - 1 before the increment) belongs to.
  long long step_epoch(long long step) const { return (step - 1) / steps_per_epoch_; }

  const PidlocConfig& config_;
  const PidlocTrainConfig& t_;
  const LaunchEnvironment& launch_;
  const CrossViewFrames frames_;
  torch::Device device_;
  const bool leader_;  // the only rank that writes anything
  const long long global_batch_;
  const fs::path out_, last_;
  std::unique_ptr<net::DataParallelGroup> group_;
  net::PidlocNet model_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  long long steps_per_epoch_ = 0;
  TrainSummary summary_;
  std::ofstream log_;
  std::optional<ProgressBar> bar_;
  double loss_sum_ = 0.0;
  int loss_count_ = 0;
  std::vector<std::size_t> order_;
  long long order_epoch_ = -1;
  std::vector<std::shared_ptr<FrameSource>> cache_;
  std::vector<char> unusable_;
};

}  // namespace

TrainSummary trainPidloc(const PidlocConfig& config, bool resume, const LaunchEnvironment& launch) {
  return TrainingRun(config, launch).train(resume);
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
