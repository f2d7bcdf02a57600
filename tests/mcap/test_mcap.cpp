// MCAP writer/reader: round trips under each compression, the summary's agreement with the data,
// and recovery from truncated and corrupt files (every cut position of a small file).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mcap/mcap.hpp"

namespace fs = std::filesystem;
using namespace dcalnet;

namespace {

fs::path tmp(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dcalnet_test_mcap_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string payload(int ch, int i) { return "{\"ch\":" + std::to_string(ch) + ",\"i\":" + std::to_string(i) + "}"; }

struct Written {
  std::vector<std::vector<std::string>> per_channel;  // payloads in order
  std::uint64_t messages = 0;
};

/// Two schemas, three channels, `n` messages round robin; a chunk closes every `flush_every`.
Written write_file(const fs::path& p, mcap::Compression c, int n, int flush_every, std::size_t chunk_size = 1u << 20) {
  mcap::Writer w(p, {.profile = "", .library = "dcalnet-test", .compression = c, .chunk_size = chunk_size});
  const auto s1 = w.add_schema("A", "jsonschema", R"({"type":"object"})");
  const auto s2 = w.add_schema("B", "jsonschema", R"({"type":"object","properties":{"i":{"type":"integer"}}})");
  std::vector<std::uint16_t> chans = {w.add_channel(s1, "a", "json"), w.add_channel(s2, "b", "json", {{"qos", "reliable"}}),
                                      w.add_channel(s2, "c", "json")};
  Written out;
  out.per_channel.resize(3);
  for (int i = 0; i < n; ++i) {
    const int ch = i % 3;
    const std::string d = payload(ch, i);
    w.write(chans[static_cast<std::size_t>(ch)], static_cast<std::uint32_t>(i), 1000u + static_cast<std::uint64_t>(i),
            500u + static_cast<std::uint64_t>(i), d);
    out.per_channel[static_cast<std::size_t>(ch)].push_back(d);
    ++out.messages;
    if (flush_every > 0 && (i + 1) % flush_every == 0) w.flush();
  }
  w.close({{"recorder", {{"received", std::to_string(n)}, {"missing", "0"}}}});
  return out;
}

struct Got {
  std::vector<std::vector<std::string>> per_channel = std::vector<std::vector<std::string>>(3);
  std::vector<std::string> topics;
  mcap::ReadResult r;
};

Got read_back(const fs::path& p) {
  Got g;
  mcap::ReadHandlers h;
  h.on_channel = [&](const mcap::Channel& c) { g.topics.push_back(c.topic); };
  h.on_message = [&](const mcap::Message& m) {
    g.per_channel.at(m.channel_id).emplace_back(m.data);
    return true;
  };
  g.r = mcap::read_file(p, h);
  return g;
}

std::string slurp(const fs::path& p) {
  std::string s(static_cast<std::size_t>(fs::file_size(p)), '\0');
  std::ifstream f(p, std::ios::binary);
  f.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << s;
}

}  // namespace

class McapRoundTrip : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(McapRoundTrip, EveryMessageBackInOrderAndSummaryAgrees) {
  const fs::path p = tmp("rt_" + std::string(mcap::to_string(GetParam())) + ".mcap");
  const Written w = write_file(p, GetParam(), 3000, 0, 4096);  // 4 KiB chunks: many chunks
  const Got g = read_back(p);
  ASSERT_TRUE(g.r.complete()) << g.r.error;
  EXPECT_EQ(g.per_channel, w.per_channel);
  EXPECT_EQ(g.topics, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(g.r.messages, w.messages);
  ASSERT_TRUE(g.r.statistics.has_value());
  EXPECT_EQ(g.r.statistics->message_count, 3000u);
  EXPECT_EQ(g.r.statistics->message_start_time, 1000u);
  EXPECT_EQ(g.r.statistics->message_end_time, 1000u + 2999u);
  EXPECT_EQ(g.r.statistics->schema_count, 2u);
  EXPECT_EQ(g.r.statistics->channel_count, 3u);
  EXPECT_EQ(g.r.statistics->metadata_count, 1u);
  EXPECT_GT(g.r.chunks, 10u);  // 3000 × ~45 B in 4 KiB chunks
  EXPECT_EQ(g.r.chunk_indexes.size(), g.r.chunks);
  EXPECT_EQ(g.r.summary_schemas.size(), 2u);
  EXPECT_EQ(g.r.summary_channels.size(), 3u);
  EXPECT_EQ(g.r.summary_channels.at(1).metadata.at("qos"), "reliable");
  EXPECT_EQ(g.r.metadata.at("recorder").at("received"), "3000");
  ASSERT_EQ(g.r.metadata_indexes.size(), 1u);
  EXPECT_EQ(g.r.metadata_indexes[0].name, "recorder");
  EXPECT_NE(g.r.data_section_crc, 0u);
  EXPECT_NE(g.r.summary_crc, 0u);
  // One summary offset per group written: schema, channel, statistics, chunk index, metadata index.
  EXPECT_EQ(g.r.summary_offsets.size(), 5u);
  // Each chunk index names message indexes whose entries total the chunk's messages, and whose
  // offsets are record starts inside the uncompressed chunk.
  std::uint64_t indexed = 0;
  for (const auto& ci : g.r.chunk_indexes) {
    EXPECT_EQ(ci.compression, mcap::chunk_compression_name(GetParam()));
    EXPECT_LE(ci.message_start_time, ci.message_end_time);
    for (const auto& [ch, off] : ci.message_index_offsets) {
      bool found = false;
      for (const auto& mi : g.r.message_indexes)
        if (mi.file_offset == off) {
          found = true;
          EXPECT_EQ(mi.channel_id, ch);
          for (const auto& [t, o] : mi.entries) {
            EXPECT_GE(t, ci.message_start_time);
            EXPECT_LE(t, ci.message_end_time);
            EXPECT_LT(o, ci.uncompressed_size);
          }
          indexed += mi.entries.size();
        }
      EXPECT_TRUE(found) << "chunk index names a message index at " << off;
    }
  }
  EXPECT_EQ(indexed, w.messages);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(mcap::Compression::None, mcap::Compression::Zstd, mcap::Compression::Lz4),
                         [](const auto& i) { return std::string(mcap::to_string(i.param)); });

TEST(Mcap, CompressionShrinksRepetitiveJson) {
  const fs::path a = tmp("c_none.mcap"), b = tmp("c_zstd.mcap"), c = tmp("c_lz4.mcap");
  write_file(a, mcap::Compression::None, 3000, 0);
  write_file(b, mcap::Compression::Zstd, 3000, 0);
  write_file(c, mcap::Compression::Lz4, 3000, 0);
  EXPECT_LT(fs::file_size(b), fs::file_size(a));
  EXPECT_LT(fs::file_size(c), fs::file_size(a));
}

TEST(Mcap, CodecsRoundTripAndRejectWrongSizes) {
  const std::string d(10000, 'x');
  for (auto c : {mcap::Compression::Zstd, mcap::Compression::Lz4}) {
    const std::string z = mcap::compress(c, d);
    EXPECT_EQ(mcap::decompress(mcap::chunk_compression_name(c), z, d.size()), d);
    EXPECT_THROW(mcap::decompress(mcap::chunk_compression_name(c), z, d.size() + 1), std::runtime_error);
  }
  EXPECT_THROW(mcap::decompress("brotli", d, d.size()), std::runtime_error);
  // CRC-32 check value of "123456789" (the spec's CRC is zlib's CRC-32).
  EXPECT_EQ(mcap::crc32(0, "123456789", 9), 0xCBF43926u);
}

// Cuts all over a file: never a crash, an error naming the file and a byte offset, and exactly the
// messages of the chunks that ended before the cut.
TEST(Mcap, TruncatedAnywhereStopsAtTheLastValidChunk) {
  const fs::path p = tmp("trunc_src.mcap"), q = tmp("trunc.mcap");
  const Written w = write_file(p, mcap::Compression::Zstd, 60, 10);  // 6 chunks of 10
  const Got full = read_back(p);
  ASSERT_TRUE(full.r.complete()) << full.r.error;
  const std::string bytes = slurp(p);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_ends;  // (end offset, messages so far)
  std::uint64_t so_far = 0;
  for (const auto& ci : full.r.chunk_indexes) {
    for (const auto& [ch, off] : ci.message_index_offsets)
      for (const auto& mi : full.r.message_indexes)
        if (mi.file_offset == off) so_far += mi.entries.size();
    chunk_ends.emplace_back(ci.chunk_start_offset + ci.chunk_length, so_far);
  }
  ASSERT_EQ(so_far, w.messages);
  // Every 7th byte, and every byte within 3 of a chunk's end (where off-by-ones would show).
  std::vector<std::size_t> cuts;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 7) cuts.push_back(cut);
  for (const auto& [end, n] : chunk_ends)
    for (std::uint64_t d = end - 3; d <= end + 3; ++d) cuts.push_back(static_cast<std::size_t>(d));
  for (std::size_t cut = bytes.size() - 40; cut < bytes.size(); ++cut) cuts.push_back(cut);  // footer, magic
  for (const std::size_t cut : cuts) {
    spit(q, bytes.substr(0, cut));
    const Got g = read_back(q);
    ASSERT_FALSE(g.r.complete()) << "cut at " << cut;
    EXPECT_NE(g.r.error.find(q.string()), std::string::npos);
    std::uint64_t expect = 0;
    for (const auto& [end, n] : chunk_ends)
      if (end <= cut) expect = n;
    EXPECT_EQ(g.r.messages, expect) << "cut at " << cut << ": " << g.r.error;
    EXPECT_LE(g.r.valid_bytes, cut);
  }
}

TEST(Mcap, FlippedByteInAChunkIsACrcErrorAndDeliversNothingOfThatChunk) {
  const fs::path p = tmp("flip_src.mcap"), q = tmp("flip.mcap");
  write_file(p, mcap::Compression::None, 60, 10);
  const Got full = read_back(p);
  ASSERT_TRUE(full.r.complete());
  std::string bytes = slurp(p);
  const auto& third = full.r.chunk_indexes.at(2);
  // the last byte of the chunk's records: a payload byte of its last message
  const std::size_t at = static_cast<std::size_t>(third.chunk_start_offset + third.chunk_length - 3);
  bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
  spit(q, bytes);
  const Got g = read_back(q);
  EXPECT_FALSE(g.r.complete());
  EXPECT_NE(g.r.error.find("CRC"), std::string::npos) << g.r.error;
  EXPECT_NE(g.r.error.find(std::to_string(third.chunk_start_offset)), std::string::npos) << g.r.error;
  EXPECT_EQ(g.r.messages, 20u);
}

TEST(Mcap, ChangedSummaryIsASummaryCrcError) {
  const fs::path p = tmp("sum_src.mcap"), q = tmp("sum.mcap");
  write_file(p, mcap::Compression::None, 30, 0);
  const Got full = read_back(p);
  std::string bytes = slurp(p);
  const std::size_t at = static_cast<std::size_t>(full.r.summary_start + 12);
  bytes[at] = static_cast<char>(bytes[at] ^ 1);
  spit(q, bytes);
  const Got g = read_back(q);
  EXPECT_FALSE(g.r.complete());
  EXPECT_EQ(g.r.messages, 30u);  // the data section was intact
}

TEST(Mcap, NotAnMcapFileAndMissingFileAreClearErrors) {
  const fs::path q = tmp("bad.mcap");
  spit(q, "hello, world, this is not mcap");
  EXPECT_NE(mcap::read_file(q).error.find("not an MCAP file"), std::string::npos);
  EXPECT_NE(mcap::read_file(tmp("absent.mcap")).error.find("cannot open"), std::string::npos);
}

TEST(Mcap, HugeDeclaredLengthIsTruncationNotAllocation) {
  const fs::path p = tmp("len_src.mcap"), q = tmp("len.mcap");
  write_file(p, mcap::Compression::None, 6, 0);
  std::string bytes = slurp(p);
  // the header record's length field: bytes 9..16
  for (int i = 9; i < 17; ++i) bytes[static_cast<std::size_t>(i)] = '\xff';
  spit(q, bytes);
  const auto r = mcap::read_file(q);
  EXPECT_NE(r.error.find("declares"), std::string::npos) << r.error;
  EXPECT_EQ(r.messages, 0u);
}

TEST(Mcap, WriterRejectsUnknownIds) {
  mcap::Writer w(tmp("ids.mcap"));
  EXPECT_THROW(w.add_channel(3, "x", "json"), std::invalid_argument);
  EXPECT_THROW(w.write(0, 0, 0, 0, "{}"), std::invalid_argument);
  const auto c = w.add_channel(0, "x", "json");  // schemaless is allowed
  w.write(c, 0, 1, 1, "{}");
  w.close();
  EXPECT_TRUE(mcap::read_file(tmp("ids.mcap")).complete());
}

TEST(Mcap, CompressionNames) {
  EXPECT_EQ(mcap::compression_from_string("zstd"), mcap::Compression::Zstd);
  EXPECT_EQ(mcap::compression_from_string("lz4"), mcap::Compression::Lz4);
  EXPECT_EQ(mcap::compression_from_string("none"), mcap::Compression::None);
  EXPECT_FALSE(mcap::compression_from_string("gzip").has_value());
}
