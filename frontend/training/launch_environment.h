#pragma once
// A process's place in a data-parallel training job, read from the environment that torchrun
// sets (and with it SLURM wrappers and Kubernetes' PyTorchJob operator): RANK, WORLD_SIZE,
// LOCAL_RANK, MASTER_ADDR and MASTER_PORT. scripts/train_distributed.sh sets the same variables
// for N processes on one machine.

#include <functional>
#include <string>

namespace pidloc {

struct LaunchEnvironment {
  int rank = 0;        // this process, 0 .. world_size - 1; rank 0 hosts the rendezvous store
  int world_size = 1;  // processes in the job
  int local_rank = 0;  // this process among those on its machine (picks cuda:LOCAL_RANK)
  std::string master_addr = "127.0.0.1";  // where rank 0's TCPStore listens
  int master_port = 29500;                // torchrun's default

  bool distributed() const { return world_size > 1; }
};

// No WORLD_SIZE in the environment (or WORLD_SIZE=1): one process. Otherwise every variable must
// be present and valid; a bad one is a DataError naming it, what was expected and what was found.
LaunchEnvironment readLaunchEnvironment();

// The same, with the variables looked up through `lookup` (null for an unset variable).
LaunchEnvironment parseLaunchEnvironment(const std::function<const char*(const char*)>& lookup);

}  // namespace pidloc
