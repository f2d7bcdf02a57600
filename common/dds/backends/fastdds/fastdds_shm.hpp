#pragma once
// Internal to the Fast DDS backend: removal of Fast DDS shared-memory transport files
// (/dev/shm/fastrtps_*) that no live process holds any more — what `fastdds shm clean` does.
#include <chrono>

namespace dcalnet::dds::fastdds {

/// Removes every Fast DDS SHM segment/port whose lock files nobody holds, skipping files younger
/// than `min_age` (a participant being created right now may not have locked them yet).
/// Returns the number of segments/ports removed. Never touches a segment a live process holds.
int clean_unused_shm(std::chrono::milliseconds min_age);

}  // namespace dcalnet::dds::fastdds
