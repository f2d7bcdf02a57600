#pragma once
// Fast DDS leaves segments in /dev/shm when a process dies without its destructors (SIGKILL, a
// crash): data-sharing pools (fast_datasharing_*), SHM transport segments and port queues
// (fastrtps_*, and their sem.fastrtps_* semaphores). After a run the launcher removes the ones that
// appeared during the run and that no live process has open or mapped — never another user's
// segment in use (other runs may share the machine).
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace dcalnet::launcher {

/// Names in `dir` that look like Fast DDS shared memory.
std::set<std::string> fastdds_shm_entries(const std::filesystem::path& dir = "/dev/shm");

/// Every /dev/shm path any live process has open or mapped (read from /proc/*/fd and /proc/*/maps).
std::set<std::string> shm_in_use(const std::filesystem::path& dir = "/dev/shm");

/// Removes the Fast DDS entries of `dir` not in `before` and not in use; returns what it removed.
std::vector<std::string> clean_fastdds_shm(const std::set<std::string>& before,
                                           const std::filesystem::path& dir = "/dev/shm");

}  // namespace dcalnet::launcher
