#pragma once
// Deterministic, non-trivial samples of every topic type for the DDS probe and tests: sample i of
// type T is a pure function of i (and, for tables, of the table shape), so a subscriber in another
// process can recompute what it should have received and compare bit for bit.
//
// The values exercise what a wire format can get wrong: every vector length from 0 to the type's
// bound, NaN / ±inf / −0.0 / denormals / extremes among the doubles, strings from empty to 6 kB
// with UTF-8, extreme integers, several key values per topic, and table chunks of up to 400 rows
// with every n ≤ kMaxJoints and r ≤ kMaxParams.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "dds/messages.hpp"

namespace dcalnet::dds::probe {

/// Shape of generated table chunks: `chunks` chunks; rows_per_chunk = 0 means a varying number of
/// rows and varying n, r per chunk (round-trip mode); otherwise fixed-size chunks of a table of
/// total_rows rows with the given n, r (the 60 000-row late-joiner test).
struct TableShape {
  std::uint32_t total_rows = 0;
  std::uint32_t rows_per_chunk = 0;
  std::uint16_t n = 2, r = 3;
};

/// The i-th sample of each type. index_of() recovers i from a received sample.
template <class T>
T make_sample(std::uint64_t i, const TableShape& shape = {});
template <class T>
std::uint64_t index_of(const T& s);
/// The key of a sample, as text (samples with equal keys must arrive in order).
template <class T>
std::string key_of(const T& s);

/// nullopt if a and b are identical (doubles compared bit for bit), else the first difference.
template <class T>
std::optional<std::string> diff(const T& a, const T& b);

/// Number of chunks a TableShape with fixed chunks produces.
std::uint64_t chunk_count(const TableShape& shape);

}  // namespace dcalnet::dds::probe
