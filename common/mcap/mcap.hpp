#pragma once
// MCAP files (https://mcap.dev/spec, format version "0"): a writer that produces chunked, indexed
// files (chunks with CRCs and message indexes, chunk indexes, statistics, metadata + metadata
// indexes, summary, summary offsets, footer) and a reader that walks a file record by record and,
// on a truncated or corrupt file, stops at the last valid record and says what it read.
//
//   mcap::Writer w("run.mcap", {.compression = mcap::Compression::Zstd});
//   auto s = w.add_schema("dcalnet.JointState", "jsonschema", schema_text);
//   auto c = w.add_channel(s, "dcalnet/joint_state", "json");
//   w.write(c, seq, log_ns, publish_ns, payload);   // one Message record per sample
//   w.flush();                                       // closes the open chunk (the recorder: every second)
//   w.close({{"recorder", {{"key", "value"}}}});     // metadata, data end, summary, footer
//
// Why a chunk is closed at least once a second by its user (flush): a process killed with SIGKILL
// leaves the data written so far, and the reader recovers every complete chunk, so at most the open
// chunk (≤ 1 s) is lost.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dcalnet::mcap {

inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  Header = 0x01, Footer = 0x02, Schema = 0x03, Channel = 0x04, Message = 0x05, Chunk = 0x06,
  MessageIndex = 0x07, ChunkIndex = 0x08, Attachment = 0x09, AttachmentIndex = 0x0A,
  Statistics = 0x0B, Metadata = 0x0C, MetadataIndex = 0x0D, SummaryOffset = 0x0E, DataEnd = 0x0F,
};
std::string_view to_string(Opcode op);

enum class Compression { None, Zstd, Lz4 };
/// "none" | "zstd" | "lz4"
std::optional<Compression> compression_from_string(std::string_view s);
/// The name used on the command line ("none", "zstd", "lz4").
std::string_view to_string(Compression c);
/// The chunk record's `compression` field ("", "zstd", "lz4").
std::string_view chunk_compression_name(Compression c);

using StringMap = std::map<std::string, std::string>;

struct WriterOptions {
  std::string profile;                ///< Header.profile ("" = none)
  std::string library = "dcalnet";    ///< Header.library
  Compression compression = Compression::None;
  std::size_t chunk_size = 1u << 20;  ///< a chunk is closed once its records reach this many bytes
};

/// Counts of what a writer wrote (also what the Statistics record says).
struct WriterStats {
  std::uint64_t messages = 0, chunks = 0, schemas = 0, channels = 0, metadata = 0;
  std::uint64_t bytes = 0;  ///< file size so far
  std::map<std::uint16_t, std::uint64_t> channel_messages;
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and header; throws naming the file on error.
  Writer(const std::filesystem::path& path, WriterOptions opt = {});
  ~Writer();  ///< closes the file if close() was not called (errors are logged to stderr)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Schema ids start at 1 (0 means "no schema" in MCAP).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view data);
  /// `schema_id` 0 = schemaless channel. Channel ids start at 0.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding, const StringMap& metadata = {});
  /// One Message record. Times in ns (log_time: when recorded; publish_time: the source's stamp).
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, std::string_view data);
  /// A Metadata record in the data section (indexed in the summary).
  void add_metadata(const std::string& name, const StringMap& entries);
  /// Writes the open chunk (if any) and its message indexes, then flushes to the OS.
  void flush();
  /// flush(), the metadata given here, Data End, the summary, summary offsets, footer and magic.
  void close(const std::map<std::string, StringMap>& final_metadata = {});
  bool closed() const { return file_ == nullptr; }

  const WriterStats& stats() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time, end_time, offset, length;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length, compressed_size, uncompressed_size;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset, length;
    std::string name;
  };
  void out(const void* p, std::size_t n);  ///< to the file, counting offset and the data CRC
  void out_record(Opcode op, const std::string& body);
  void in_chunk_record(Opcode op, const std::string& body);
  std::string schema_body(std::uint16_t id) const;
  std::string channel_body(std::uint16_t id) const;

  std::filesystem::path path_;
  WriterOptions opt_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool in_summary_ = false;
  // open chunk
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  // what the summary repeats
  struct SchemaRec { std::string name, encoding, data; };
  struct ChannelRec { std::uint16_t schema_id; std::string topic, encoding; StringMap metadata; };
  std::vector<SchemaRec> schemas_;
  std::vector<ChannelRec> channels_;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<MetadataIndexEntry> metadata_indexes_;
  std::uint64_t first_time_ = 0, last_time_ = 0;
  WriterStats stats_;
};

// ---- reading ----------------------------------------------------------------------------------

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  StringMap metadata;
};
/// A message as the reader hands it over: `data` is valid only during the callback.
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::string_view data;
};
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};
struct ChunkIndex {
  std::uint64_t message_start_time = 0, message_end_time = 0, chunk_start_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};
struct MessageIndex {
  std::uint64_t file_offset = 0;  ///< where the record starts
  std::uint16_t channel_id = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> entries;  ///< (log_time, offset in chunk records)
};
struct MetadataIndex {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};
struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0, group_length = 0;
};

/// What a read found. `error` is empty for a complete, valid file; otherwise it names the file,
/// the byte offset and what was wrong, and the counts say what was read before it.
struct ReadResult {
  std::string error;
  bool complete() const { return error.empty(); }
  std::string header_profile, header_library;
  std::uint64_t records = 0, messages = 0, chunks = 0;
  std::uint64_t valid_bytes = 0;  ///< offset just past the last valid record
  std::map<std::uint16_t, std::uint64_t> channel_messages;
  std::map<std::string, StringMap> metadata;  ///< by record name (data section)
  // summary section (present once the file was closed)
  bool has_data_end = false, has_footer = false;
  std::uint32_t data_section_crc = 0, summary_crc = 0;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<SummaryOffset> summary_offsets;
  std::vector<std::uint64_t> chunk_offsets;  ///< file offsets of the data section's chunk records
  std::vector<MessageIndex> message_indexes;
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::map<std::uint16_t, Schema> summary_schemas;
  std::map<std::uint16_t, Channel> summary_channels;
};

struct ReadHandlers {
  std::function<void(const Schema&)> on_schema;
  std::function<void(const Channel&)> on_channel;
  /// Return false to stop reading (the result then says "stopped").
  std::function<bool(const Message&)> on_message;
};

/// Reads `path` from start to end, checking the magic, every record's length, every chunk's CRC
/// and size, the data-section and summary CRCs, and that the file ends with footer + magic.
/// Never throws for bad content: the first problem ends the read and is described in `error`.
/// Schemas and channels of the data section are delivered before any message that uses them.
ReadResult read_file(const std::filesystem::path& path, const ReadHandlers& handlers = {});

/// One line for a user: "N messages on M channels in K chunks" (+ the error, if any).
std::string describe(const ReadResult& r);

// ---- codecs (exposed for tests) ----------------------------------------------------------------
std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t n);
std::string compress(Compression c, std::string_view data);
/// Throws std::runtime_error when the data does not decompress to exactly `size` bytes.
std::string decompress(std::string_view compression, std::string_view data, std::uint64_t size);

}  // namespace dcalnet::mcap
