// MCAP writer: record layouts exactly as in the specification, section "Records".
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "mcap/binary.hpp"
#include "mcap/mcap.hpp"

namespace dcalnet::mcap {

using bin::put;
using bin::put_str;

namespace {

void put_map(std::string& o, const StringMap& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    put_str(body, k);
    put_str(body, v);
  }
  put<std::uint32_t>(o, static_cast<std::uint32_t>(body.size()));
  o += body;
}

std::string record(Opcode op, const std::string& body) {
  std::string r;
  r.reserve(body.size() + 9);
  put<std::uint8_t>(r, static_cast<std::uint8_t>(op));
  put<std::uint64_t>(r, body.size());
  r += body;
  return r;
}

}  // namespace

Writer::Writer(const std::filesystem::path& path, WriterOptions opt) : path_(path), opt_(std::move(opt)) {
  if (opt_.chunk_size == 0) throw std::invalid_argument(path_.string() + ": MCAP chunk_size must be > 0");
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw std::runtime_error(path_.string() + ": cannot create MCAP file: " + std::strerror(errno));
  out(kMagic, sizeof kMagic);
  std::string h;
  put_str(h, opt_.profile);
  put_str(h, opt_.library);
  out_record(Opcode::Header, h);
  std::fflush(file_);
}

Writer::~Writer() {
  if (!file_) return;
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: closing the MCAP file failed: %s\n", path_.c_str(), e.what());
    if (file_) std::fclose(file_);
    file_ = nullptr;
  }
}

void Writer::out(const void* p, std::size_t n) {
  if (!file_) throw std::logic_error(path_.string() + ": MCAP writer already closed");
  if (std::fwrite(p, 1, n, file_) != n)
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
  if (!in_summary_) data_crc_ = crc32(data_crc_, p, n);
  offset_ += n;
  stats_.bytes = offset_;
}

void Writer::out_record(Opcode op, const std::string& body) {
  const std::string r = record(op, body);
  out(r.data(), r.size());
}

void Writer::in_chunk_record(Opcode op, const std::string& body) {
  put<std::uint8_t>(chunk_, static_cast<std::uint8_t>(op));
  put<std::uint64_t>(chunk_, body.size());
  chunk_ += body;
}

std::string Writer::schema_body(std::uint16_t id) const {
  const SchemaRec& s = schemas_.at(id - 1u);
  std::string b;
  put<std::uint16_t>(b, id);
  put_str(b, s.name);
  put_str(b, s.encoding);
  put_str(b, s.data);  // bytes with a u32 length, like a string
  return b;
}

std::string Writer::channel_body(std::uint16_t id) const {
  const ChannelRec& c = channels_.at(id);
  std::string b;
  put<std::uint16_t>(b, id);
  put<std::uint16_t>(b, c.schema_id);
  put_str(b, c.topic);
  put_str(b, c.encoding);
  put_map(b, c.metadata);
  return b;
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, std::string_view data) {
  if (schemas_.size() >= 0xfffe) throw std::length_error(path_.string() + ": too many MCAP schemas");
  schemas_.push_back({name, encoding, std::string(data)});
  const auto id = static_cast<std::uint16_t>(schemas_.size());
  // Inside the chunk, so that a stream reader meets the schema before the messages that use it.
  in_chunk_record(Opcode::Schema, schema_body(id));
  ++stats_.schemas;
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding, const StringMap& metadata) {
  if (schema_id > schemas_.size())
    throw std::invalid_argument(path_.string() + ": channel '" + topic + "' names unknown schema " + std::to_string(schema_id));
  if (channels_.size() >= 0xffff) throw std::length_error(path_.string() + ": too many MCAP channels");
  channels_.push_back({schema_id, topic, message_encoding, metadata});
  const auto id = static_cast<std::uint16_t>(channels_.size() - 1);
  in_chunk_record(Opcode::Channel, channel_body(id));
  ++stats_.channels;
  return id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, std::string_view data) {
  if (channel_id >= channels_.size())
    throw std::invalid_argument(path_.string() + ": message on unknown channel " + std::to_string(channel_id));
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  put<std::uint8_t>(chunk_, static_cast<std::uint8_t>(Opcode::Message));
  put<std::uint64_t>(chunk_, 2 + 4 + 8 + 8 + data.size());
  put<std::uint16_t>(chunk_, channel_id);
  put<std::uint32_t>(chunk_, sequence);
  put<std::uint64_t>(chunk_, log_time);
  put<std::uint64_t>(chunk_, publish_time);
  chunk_.append(data);
  if (stats_.messages == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++stats_.messages;
  ++stats_.channel_messages[channel_id];
  if (chunk_.size() >= opt_.chunk_size) flush();
}

void Writer::add_metadata(const std::string& name, const StringMap& entries) {
  flush();  // keep the data section's order: the open chunk first
  std::string b;
  put_str(b, name);
  put_map(b, entries);
  metadata_indexes_.push_back({offset_, 9 + b.size(), name});
  out_record(Opcode::Metadata, b);
  ++stats_.metadata;
  std::fflush(file_);
}

void Writer::flush() {
  if (!file_) return;
  if (!chunk_.empty()) {
    // Uncompressed, the records are written from chunk_ itself: no copy of the ~1 MB chunk (two
    // copies and their page faults per chunk were a visible cost of the recorder, perf).
    std::string compressed;
    if (opt_.compression != Compression::None) compressed = compress(opt_.compression, chunk_);
    const std::string_view body_records = opt_.compression == Compression::None ? std::string_view(chunk_) : std::string_view(compressed);
    std::string b;  // the chunk's fields before the records
    put<std::uint64_t>(b, chunk_has_messages_ ? chunk_start_ : 0);
    put<std::uint64_t>(b, chunk_has_messages_ ? chunk_end_ : 0);
    put<std::uint64_t>(b, chunk_.size());
    put<std::uint32_t>(b, crc32(0, chunk_.data(), chunk_.size()));
    put_str(b, chunk_compression_name(opt_.compression));
    put<std::uint64_t>(b, body_records.size());
    ChunkIndexEntry ci{};
    ci.start_time = chunk_has_messages_ ? chunk_start_ : 0;
    ci.end_time = chunk_has_messages_ ? chunk_end_ : 0;
    ci.offset = offset_;
    ci.length = 9 + b.size() + body_records.size();
    ci.compressed_size = body_records.size();
    ci.uncompressed_size = chunk_.size();
    std::string head;
    put<std::uint8_t>(head, static_cast<std::uint8_t>(Opcode::Chunk));
    put<std::uint64_t>(head, b.size() + body_records.size());
    head += b;
    out(head.data(), head.size());
    out(body_records.data(), body_records.size());
    const std::uint64_t index_start = offset_;
    for (const auto& [ch, entries] : chunk_index_) {  // std::map: channel order
      std::string m;
      put<std::uint16_t>(m, ch);
      put<std::uint32_t>(m, static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, off] : entries) {
        put<std::uint64_t>(m, t);
        put<std::uint64_t>(m, off);
      }
      ci.message_index_offsets[ch] = offset_;
      out_record(Opcode::MessageIndex, m);
    }
    ci.message_index_length = offset_ - index_start;
    chunk_indexes_.push_back(std::move(ci));
    ++stats_.chunks;
    chunk_.clear();
    chunk_index_.clear();
    chunk_has_messages_ = false;
  }
  if (std::fflush(file_) != 0) throw std::runtime_error(path_.string() + ": flush failed: " + std::strerror(errno));
}

void Writer::close(const std::map<std::string, StringMap>& final_metadata) {
  if (!file_) return;
  flush();
  for (const auto& [name, entries] : final_metadata) add_metadata(name, entries);
  {
    std::string b;
    put<std::uint32_t>(b, data_crc_);
    out_record(Opcode::DataEnd, b);
  }
  in_summary_ = true;
  std::uint32_t summary_crc = 0;
  auto sum_record = [&](Opcode op, const std::string& body) {
    const std::string r = record(op, body);
    summary_crc = crc32(summary_crc, r.data(), r.size());
    out(r.data(), r.size());
  };
  const std::uint64_t summary_start = offset_;
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode op, auto&& write_all) {
    const std::uint64_t start = offset_;
    write_all();
    if (offset_ > start) groups.push_back({static_cast<std::uint8_t>(op), start, offset_ - start});
  };
  group(Opcode::Schema, [&] {
    for (std::size_t i = 0; i < schemas_.size(); ++i) sum_record(Opcode::Schema, schema_body(static_cast<std::uint16_t>(i + 1)));
  });
  group(Opcode::Channel, [&] {
    for (std::size_t i = 0; i < channels_.size(); ++i) sum_record(Opcode::Channel, channel_body(static_cast<std::uint16_t>(i)));
  });
  group(Opcode::Statistics, [&] {
    std::string b;
    put<std::uint64_t>(b, stats_.messages);
    put<std::uint16_t>(b, static_cast<std::uint16_t>(schemas_.size()));
    put<std::uint32_t>(b, static_cast<std::uint32_t>(channels_.size()));
    put<std::uint32_t>(b, 0);  // attachments
    put<std::uint32_t>(b, static_cast<std::uint32_t>(stats_.metadata));
    put<std::uint32_t>(b, static_cast<std::uint32_t>(stats_.chunks));
    put<std::uint64_t>(b, first_time_);
    put<std::uint64_t>(b, last_time_);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(stats_.channel_messages.size() * 10));
    for (const auto& [ch, n] : stats_.channel_messages) {
      put<std::uint16_t>(b, ch);
      put<std::uint64_t>(b, n);
    }
    sum_record(Opcode::Statistics, b);
  });
  group(Opcode::ChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) {
      std::string b;
      put<std::uint64_t>(b, ci.start_time);
      put<std::uint64_t>(b, ci.end_time);
      put<std::uint64_t>(b, ci.offset);
      put<std::uint64_t>(b, ci.length);
      put<std::uint32_t>(b, static_cast<std::uint32_t>(ci.message_index_offsets.size() * 10));
      for (const auto& [ch, off] : ci.message_index_offsets) {
        put<std::uint16_t>(b, ch);
        put<std::uint64_t>(b, off);
      }
      put<std::uint64_t>(b, ci.message_index_length);
      put_str(b, chunk_compression_name(opt_.compression));
      put<std::uint64_t>(b, ci.compressed_size);
      put<std::uint64_t>(b, ci.uncompressed_size);
      sum_record(Opcode::ChunkIndex, b);
    }
  });
  group(Opcode::MetadataIndex, [&] {
    for (const auto& mi : metadata_indexes_) {
      std::string b;
      put<std::uint64_t>(b, mi.offset);
      put<std::uint64_t>(b, mi.length);
      put_str(b, mi.name);
      sum_record(Opcode::MetadataIndex, b);
    }
  });
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::string b;
    put<std::uint8_t>(b, g.group_opcode);
    put<std::uint64_t>(b, g.group_start);
    put<std::uint64_t>(b, g.group_length);
    sum_record(Opcode::SummaryOffset, b);
  }
  // Footer: the summary CRC covers the summary, the summary offsets and the footer up to (not
  // including) the CRC field itself.
  std::string f;
  put<std::uint8_t>(f, static_cast<std::uint8_t>(Opcode::Footer));
  put<std::uint64_t>(f, 8 + 8 + 4);
  put<std::uint64_t>(f, summary_start);
  put<std::uint64_t>(f, summary_offset_start);
  summary_crc = crc32(summary_crc, f.data(), f.size());
  put<std::uint32_t>(f, summary_crc);
  out(f.data(), f.size());
  out(kMagic, sizeof kMagic);
  const bool ok = std::fflush(file_) == 0;
  const bool closed_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed_ok) throw std::runtime_error(path_.string() + ": closing failed: " + std::strerror(errno));
}

}  // namespace dcalnet::mcap
