#include "pidloc/frontend/training/internal/data_parallel.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#if defined(PIDLOC_WITH_NCCL)
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <thread>

namespace pidloc::net {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) {
  return {s.begin(), s.end()};
}
std::string text(const std::vector<std::uint8_t>& b) {
  return {b.begin(), b.end()};
}

bool isLoopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

// The device Gloo binds to. On one machine (MASTER_ADDR on the loopback) that is the loopback;
// on a cluster the interface named by GLOO_SOCKET_IFNAME, as in PyTorch, or else the address the
// host name resolves to.
std::shared_ptr<::gloo::transport::Device> glooDevice(const LaunchEnvironment& launch) {
  if (isLoopback(launch.master_addr))
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME"))
    return c10d::ProcessGroupGloo::createDeviceForInterface(interface);
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

std::string describe(const std::exception& e) {
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) return c10->what_without_backtrace();
  return e.what();
}

}  // namespace

DataParallelGroup::DataParallelGroup(const LaunchEnvironment& launch, const torch::Device& device,
                                     std::chrono::milliseconds timeout)
    : launch_(launch),
      // A lost rank is named after a grace period for the survivors to report; the collective's
      // own timeout leaves room for it, so the run ends within `timeout` in all.
      grace_(std::min<std::chrono::milliseconds>(timeout / 4, std::chrono::seconds(3))),
      timeout_(timeout - grace_) {
  c10d::TCPStoreOptions store_options;
  store_options.port = std::uint16_t(launch.master_port);
  store_options.isServer = launch.rank == 0;
  store_options.numWorkers = std::size_t(launch.world_size);
  store_options.waitWorkers = true;
  store_options.timeout = timeout;
  try {
    store_ = c10::make_intrusive<c10d::TCPStore>(launch.master_addr, store_options);
    if (device.is_cuda()) {
#if defined(PIDLOC_WITH_NCCL)
      auto options = c10d::ProcessGroupNCCL::Options::create();
      options->timeout = timeout_;
      group_ = c10::make_intrusive<c10d::ProcessGroupNCCL>(store_, launch.rank, launch.world_size,
                                                           options);
#else
      throw std::runtime_error(
          "train.device is CUDA, but this build has no NCCL (it was built against a LibTorch "
          "without CUDA, or nccl.h was not found); train on cpu with Gloo");
#endif
    } else {
      auto options = c10d::ProcessGroupGloo::Options::create(timeout_);
      options->devices.push_back(glooDevice(launch));
      options->threads = 1;  // one collective at a time: the training loop waits for each
      group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store_, launch.rank, launch.world_size,
                                                           options);
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format(
        "rank {} of {} could not join the job at {}:{} within {} s: {}", launch.rank,
        launch.world_size, launch.master_addr, launch.master_port,
        std::chrono::duration_cast<std::chrono::seconds>(timeout).count(), describe(e)));
  }
  spdlog::info("rank {} of {} joined the job at {}:{} ({})", launch.rank, launch.world_size,
               launch.master_addr, launch.master_port, group_->getBackendName());
}

DataParallelGroup::~DataParallelGroup() = default;

void DataParallelGroup::requireSameOnEveryRank(const std::string& what, const std::string& value) {
  const std::string prefix = "same/" + what + "/";
  std::string differs;
  try {
    store_->set(prefix + std::to_string(rank()), bytes(value));
    if (rank() == 0) {
      for (int r = 1; r < size() && differs.empty(); ++r) {
        const std::string theirs = text(store_->get(prefix + std::to_string(r)));
        if (theirs != value)
          differs = fmt::format("rank {}'s {} is '{}', rank 0's '{}'", r, what, theirs, value);
      }
    } else {
      const std::string leader = text(store_->get(prefix + "0"));
      if (leader != value)
        differs = fmt::format("rank {}'s {} is '{}', rank 0's '{}'", rank(), what, value, leader);
    }
  } catch (const std::exception& e) {
    failCollective("comparing the " + what + " of every rank", describe(e));
  }
  if (!differs.empty())
    throw std::runtime_error("the ranks of this job disagree, so it does not start: " + differs +
                             "; start every rank with the same configuration and data");
}

void DataParallelGroup::broadcastFromRankZero(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> flat{torch::cat([&] {
    std::vector<torch::Tensor> parts;
    for (const torch::Tensor& t : tensors) parts.push_back(t.detach().reshape(-1));
    return parts;
  }())};
  try {
    c10d::BroadcastOptions options;
    options.rootRank = 0;
    group_->broadcast(flat, options)->wait(timeout_);
  } catch (const std::exception& e) {
    failCollective("the broadcast of rank 0's weights", describe(e));
  }
  std::int64_t offset = 0;
  for (const torch::Tensor& t : tensors) {
    t.copy_(flat[0].slice(0, offset, offset + t.numel()).view_as(t));
    offset += t.numel();
  }
}

std::vector<double> DataParallelGroup::averageGradients(
    const std::vector<torch::Tensor>& parameters, const std::vector<double>& scalars,
    long long step) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& p : parameters)
    parts.push_back(p.grad().defined() ? p.grad().reshape(-1)
                                       : torch::zeros({p.numel()}, p.options()));
  const torch::TensorOptions options = parameters.front().options();
  parts.push_back(torch::tensor(std::vector<float>(scalars.begin(), scalars.end()), options));
  std::vector<torch::Tensor> flat{torch::cat(parts)};
  try {
    group_->allreduce(flat)->wait(timeout_);
  } catch (const std::exception& e) {
    failCollective(fmt::format("the gradient all-reduce of step {}", step), describe(e));
  }
  flat[0].div_(double(size()));
  std::int64_t offset = 0;
  for (const torch::Tensor& p : parameters) {
    const torch::Tensor mean = flat[0].slice(0, offset, offset + p.numel()).view_as(p);
    if (p.grad().defined())
      p.mutable_grad().copy_(mean);
    else
      p.mutable_grad() = mean.clone();
    offset += p.numel();
  }
  const torch::Tensor tail = flat[0].slice(0, offset).to(torch::kCPU).to(torch::kDouble);
  return {tail.data_ptr<double>(), tail.data_ptr<double>() + tail.numel()};
}

void DataParallelGroup::failCollective(const std::string& during, const std::string& cause) {
  // Whoever is still alive says so through the store; the ranks that have not after a grace
  // period are the lost ones. If the store itself is gone, rank 0, its host, is.
  std::vector<int> lost;
  try {
    store_->set("failed/" + std::to_string(rank()), bytes(during));
    const auto deadline = std::chrono::steady_clock::now() + grace_;
    do {
      lost.clear();
      for (int r = 0; r < size(); ++r)
        if (r != rank() && !store_->check({"failed/" + std::to_string(r)})) lost.push_back(r);
      if (lost.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    } while (std::chrono::steady_clock::now() < deadline);
  } catch (const std::exception&) {
    lost = {0};
  }
  const std::string who =
      lost.empty() ? std::string("no rank (every rank reports the failure)")
      : lost == std::vector<int>{0} && rank() != 0
          ? std::string("rank 0 (the rendezvous host)")
          : fmt::format("rank{} {}", lost.size() > 1 ? "s" : "", fmt::join(lost, ", "));
  throw std::runtime_error(
      fmt::format("rank {} of {} lost {} during {}: {}", rank(), size(), who, during, cause));
}

}  // namespace pidloc::net
