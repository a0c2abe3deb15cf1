#pragma once
// Data-parallel training on LibTorch's c10d (internal: torch types).
//
// Every rank holds the whole model and computes the gradient of the mean loss over its own B
// samples of a global batch of W·B samples. The mean of those W gradients is the gradient of the
// mean loss over the global batch, which is what one process with batch W·B computes; every rank
// then takes the same optimizer step from the same weights, so the weights stay equal without
// being sent again. The gradients travel as one flat buffer per step (one all-reduce): the models
// here are about 1 MB, so buckets that overlap communication with the backward pass would buy
// nothing on a CPU. The step's scalars (the loss, the time-budget stop) ride in the same buffer,
// so every rank logs the same loss and stops at the same step.
//
// Failure: a rank that dies closes its sockets, and the collective on every other rank fails at
// once; a rank that hangs makes the collective fail after the group's timeout. Either way the
// survivors name the ranks they lost (those that did not report the failure through the store)
// and throw; the checkpoints rank 0 wrote before are whole (written through a temporary file).

#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <string>
#include <torch/csrc/distributed/c10d/ProcessGroup.hpp>
#include <torch/csrc/distributed/c10d/Store.hpp>
#include <vector>

#include "pidloc/frontend/training/launch_environment.h"

namespace pidloc::net {

class DataParallelGroup {
 public:
  // Joins the job: rank 0 hosts a TCPStore at MASTER_ADDR:MASTER_PORT and every rank connects to
  // it, then the process group forms over it: Gloo when `device` is the CPU, NCCL on CUDA. Waits
  // up to `timeout` for every rank to arrive; afterwards a collective that does not complete
  // fails, and the error naming the lost rank comes within `timeout` of the last progress.
  DataParallelGroup(const LaunchEnvironment& launch, const torch::Device& device,
                    std::chrono::milliseconds timeout);
  ~DataParallelGroup();
  DataParallelGroup(const DataParallelGroup&) = delete;
  DataParallelGroup& operator=(const DataParallelGroup&) = delete;

  int rank() const { return launch_.rank; }
  int size() const { return launch_.world_size; }

  // Refuses to start unless every rank holds the same `value` (a configuration fingerprint, the
  // training split): each rank publishes its own through the store and compares it with rank
  // 0's, and rank 0 compares every rank's, so all of them stop, naming the rank that differs.
  void requireSameOnEveryRank(const std::string& what, const std::string& value);

  // Overwrites `tensors` on every rank with rank 0's (the weights at the start).
  void broadcastFromRankZero(const std::vector<torch::Tensor>& tensors);

  // Replaces each parameter's gradient by its mean over the ranks (a parameter without a
  // gradient counts as zero) and returns the mean of `scalars` over the ranks. `step` names the
  // step in the error if a rank is lost.
  std::vector<double> averageGradients(const std::vector<torch::Tensor>& parameters,
                                       const std::vector<double>& scalars, long long step);

 private:
  [[noreturn]] void failCollective(const std::string& during, const std::string& cause);

  LaunchEnvironment launch_;
  std::chrono::milliseconds grace_;    // for the survivors to report a failure (failCollective)
  std::chrono::milliseconds timeout_;  // of one collective: the configured timeout less grace_
  c10::intrusive_ptr<c10d::Store> store_;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
};

}  // namespace pidloc::net
