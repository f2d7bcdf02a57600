#pragma once
// SeqTracker: per stream (a writer and an instance key), which sequence numbers arrived. Missing =
// numbers skipped between the first and the newest seen that never came (a late arrival fills its
// gap back in). What the recorder reports per topic: received, missing, duplicates — never a
// silent gap.
#include <cstdint>
#include <map>
#include <set>
#include <string>

namespace dcalnet::live {

struct SeqCounts {
  std::uint64_t received = 0;    ///< samples seen (duplicates included)
  std::uint64_t missing = 0;     ///< sequence numbers skipped and never filled in
  std::uint64_t duplicates = 0;  ///< a number seen twice
  std::uint64_t late = 0;        ///< arrived after a higher number (filled a gap)
  std::uint64_t streams = 0;     ///< distinct (writer, key) streams
};

class SeqTracker {
 public:
  /// One sample of stream `stream` (e.g. writer GUID + key) with sequence number `seq`.
  void add(const std::string& stream, std::uint64_t seq);
  SeqCounts counts() const;

 private:
  struct Stream {
    std::uint64_t next = 0;         ///< one past the highest seen
    bool any = false;
    std::set<std::uint64_t> holes;  ///< skipped numbers still missing (bounded: see add())
    std::uint64_t holes_dropped = 0;  ///< holes forgotten (counted as missing for good)
  };
  std::map<std::string, Stream> streams_;
  SeqCounts c_;
};

}  // namespace dcalnet::live
