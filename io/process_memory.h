#pragma once
// How the process's allocator treats freed memory, and how much memory the process holds.
//
// LibTorch on the CPU allocates and frees its tensors on every forward and backward pass. With
// glibc's defaults the freed memory goes back to the kernel (unmapped, or trimmed from the top
// of the heap), and the next pass faults it in again, page by page: perf showed about a third of
// a training step in the kernel's page-fault path. Keeping freed memory in the process took
// `pidloc train` from 4.2 to 10.7 samples/s (PID, configs/pidloc_cpu.yaml, one thread, losses
// bit-identical); bench/pidloc_benchmark measures inference both ways. The cost is memory kept
// after a peak; blocks above 32 MiB are still returned.

#include <optional>

namespace pidloc {

// Raises glibc's mmap and trim thresholds (and pads heap growth) for the rest of the process.
// The environment variable PIDLOC_KEEP_FREED_MEMORY=0 leaves glibc's defaults. Returns whether
// the settings were applied (false elsewhere than glibc, or when turned off).
bool keepFreedMemoryInProcess();

// The process's resident set now and at its peak so far, in MiB (Linux: /proc/self/statm and
// getrusage); nothing where they cannot be read.
std::optional<double> residentMegabytes();
std::optional<double> peakResidentMegabytes();

}  // namespace pidloc
