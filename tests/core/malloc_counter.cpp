#include "malloc_counter.hpp"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<long> g_count{0};
}

extern "C" void* __real_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
// Linked with -Wl,--wrap=malloc: calls to malloc from objects in this executable land here.
extern "C" void* __wrap_malloc(std::size_t size) {  // NOLINT(bugprone-reserved-identifier)
  g_count.fetch_add(1, std::memory_order_relaxed);
  return __real_malloc(size);
}

namespace dcalnet::test {
long malloc_count() { return g_count.load(std::memory_order_relaxed); }
}  // namespace dcalnet::test
