#pragma once
// Internal to the Cyclone driver: the per-type table the generated converters fill
// (cyclone_types_gen.cpp, from idl/dcalnet.idl), and what those converters use.
#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>
#include <vector>

namespace dcalnet::dds::cyclone {

/// One topic type: idlc's descriptor and the converters between the plain struct and idlc's C
/// struct (both type-erased; nullptr on success, else a static reason).
struct CycloneType {
  const dds_topic_descriptor_t* desc;
  const char* (*to_c)(const void* plain, void* c_sample);    ///< valid until the thread's next to_c
  const char* (*from_c)(const void* c_sample, void* plain);  ///< false-free: copies out
};
const CycloneType& cyclone_type(std::size_t type_index);

/// Scratch memory for the C form of sequences the plain struct does not hold contiguously
/// (sequences of structs or strings): blocks are kept and reused, so steady-state writes do not
/// allocate. What alloc() returns is zeroed and valid until the next reset().
class Arena {
 public:
  void reset() { next_ = 0; }
  template <class T>
  T* alloc(std::size_t n) {
    const std::size_t bytes = n == 0 ? 1 : n * sizeof(T);
    if (next_ == blocks_.size()) blocks_.push_back({});
    Block& b = blocks_[next_++];
    if (b.size < bytes) {
      b.data = std::make_unique<std::byte[]>(bytes);  // new[] alignment suits any C struct here
      b.size = bytes;
    }
    std::memset(b.data.get(), 0, bytes);
    return reinterpret_cast<T*>(b.data.get());
  }

 private:
  struct Block {
    std::unique_ptr<std::byte[]> data;
    std::size_t size = 0;
  };
  std::vector<Block> blocks_;
  std::size_t next_ = 0;
};

inline Arena& thread_arena() {
  thread_local Arena a;
  return a;
}

/// Points a C sequence at memory it does not own (dds_write only reads the sample).
template <class Seq, class E>
void alias(Seq& s, E* data, std::size_t n) {
  s._maximum = s._length = static_cast<std::uint32_t>(n);
  s._buffer = const_cast<std::remove_const_t<E>*>(data);
  s._release = false;
}

}  // namespace dcalnet::dds::cyclone
