// How much memory this process may use, to refuse work that cannot fit before starting it.
#pragma once

#include <cstdint>
#include <string>

namespace quadforce::io {

/// The physical memory of the machine, or the memory limit of the process's cgroup if that is
/// lower (a SLURM job's --mem, a container's --memory; cgroup v2 memory.max or v1
/// memory.limit_in_bytes of the process's own group). 0 if neither can be found.
std::uint64_t usable_memory_bytes();

/// A byte count for messages: "812 MB", "3.2 GB" (powers of 1000, three digits).
std::string describe_bytes(std::uint64_t bytes);

}  // namespace quadforce::io
