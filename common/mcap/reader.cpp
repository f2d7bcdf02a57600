// MCAP reader: walks the file record by record (never trusting a length before checking it against
// what the file holds), validates every chunk completely before handing over its messages, and on
// the first problem stops with a description and the counts of what it delivered.
#include <cerrno>
#include <cstring>
#include <memory>
#include <set>
#include <stdexcept>

#include "mcap/binary.hpp"
#include "mcap/mcap.hpp"

namespace dcalnet::mcap {

namespace {

struct Stop : std::runtime_error {
  using std::runtime_error::runtime_error;
};

StringMap get_map(bin::Cursor& c, const char* what) {
  const auto len = c.get<std::uint32_t>(what);
  bin::Cursor m(c.take(len, what));
  StringMap out;
  while (!m.done()) {
    std::string k = m.str(what);
    out[k] = m.str(what);
  }
  return out;
}

Schema parse_schema(std::string_view body) {
  bin::Cursor c(body);
  Schema s;
  s.id = c.get<std::uint16_t>("schema.id");
  s.name = c.str("schema.name");
  s.encoding = c.str("schema.encoding");
  s.data = c.str("schema.data");
  return s;
}

Channel parse_channel(std::string_view body) {
  bin::Cursor c(body);
  Channel ch;
  ch.id = c.get<std::uint16_t>("channel.id");
  ch.schema_id = c.get<std::uint16_t>("channel.schema_id");
  ch.topic = c.str("channel.topic");
  ch.message_encoding = c.str("channel.message_encoding");
  ch.metadata = get_map(c, "channel.metadata");
  return ch;
}

Message parse_message(std::string_view body) {
  bin::Cursor c(body);
  Message m;
  m.channel_id = c.get<std::uint16_t>("message.channel_id");
  m.sequence = c.get<std::uint32_t>("message.sequence");
  m.log_time = c.get<std::uint64_t>("message.log_time");
  m.publish_time = c.get<std::uint64_t>("message.publish_time");
  m.data = c.rest();
  return m;
}

template <class K>
std::map<K, std::uint64_t> get_u64_map(bin::Cursor& c, const char* what) {
  const auto len = c.get<std::uint32_t>(what);
  bin::Cursor m(c.take(len, what));
  std::map<K, std::uint64_t> out;
  while (!m.done()) {
    const K k = m.get<K>(what);
    out[k] = m.get<std::uint64_t>(what);
  }
  return out;
}

class FileReader {
 public:
  FileReader(const std::filesystem::path& p, const ReadHandlers& h, ReadResult& r) : path_(p), h_(h), r_(r) {}

  void run() {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path_.c_str(), "rb"), &std::fclose);
    if (!f) throw Stop("cannot open: " + std::string(std::strerror(errno)));
    f_ = f.get();
    std::fseek(f_, 0, SEEK_END);
    size_ = static_cast<std::uint64_t>(std::ftell(f_));
    std::fseek(f_, 0, SEEK_SET);
    unsigned char magic[8];
    if (size_ < 8 || std::fread(magic, 1, 8, f_) != 8 || std::memcmp(magic, kMagic, 8) != 0)
      throw Stop("not an MCAP file (no magic at byte 0)");
    crc_data(magic, 8);
    pos_ = r_.valid_bytes = 8;
    bool first = true;
    while (true) {
      const std::uint64_t start = pos_;
      if (pos_ == size_) {
        if (r_.has_footer) throw Stop("file ends after the footer without the closing magic");
        throw Stop(std::string("truncated at byte ") + std::to_string(pos_) +
                   (r_.has_data_end ? " (inside the summary)" : " (the file was never closed: no data end, summary or footer)"));
      }
      if (size_ - pos_ < 9) throw Stop("truncated at byte " + std::to_string(pos_) + " (a record header needs 9 bytes, " + std::to_string(size_ - pos_) + " remain)");
      data_crc_before_ = data_crc_;  // the CRCs exclude the record that carries them
      summary_before_record_ = summary_crc_;
      std::string head(9, '\0');
      read(head.data(), 9);
      bin::Cursor hc(head);
      const auto op = hc.get<std::uint8_t>("opcode");
      const auto len = hc.get<std::uint64_t>("length");
      const std::string name = opname(op);
      if (len > size_ - pos_)
        throw Stop("truncated at byte " + std::to_string(start) + ": " + name + " record declares " + std::to_string(len) +
                   " bytes, " + std::to_string(size_ - pos_) + " remain");
      std::string body(static_cast<std::size_t>(len), '\0');
      read(body.data(), body.size());
      if (first && op != static_cast<std::uint8_t>(Opcode::Header)) throw Stop("first record is " + name + ", not Header");
      first = false;
      try {
        handle(op, start, head, body);
      } catch (const bin::Short& e) {
        throw Stop("corrupt " + name + " record at byte " + std::to_string(start) + ": " + e.what());
      } catch (const Stop& e) {
        throw Stop(name + " record at byte " + std::to_string(start) + ": " + e.what());
      }
      ++r_.records;
      r_.valid_bytes = pos_;
      if (op == static_cast<std::uint8_t>(Opcode::Footer)) break;
    }
    unsigned char tail[8];
    if (size_ - pos_ < 8 || std::fread(tail, 1, 8, f_) != 8 || std::memcmp(tail, kMagic, 8) != 0)
      throw Stop("no closing magic after the footer at byte " + std::to_string(pos_));
    if (size_ - pos_ > 8) throw Stop(std::to_string(size_ - pos_ - 8) + " bytes after the closing magic");
    r_.valid_bytes = size_;
    cross_check();
  }

 private:
  static std::string opname(std::uint8_t op) {
    if (op >= 0x01 && op <= 0x0F) return std::string(to_string(static_cast<Opcode>(op)));
    return "opcode 0x" + [&] { char b[8]; std::snprintf(b, sizeof b, "%02x", op); return std::string(b); }();
  }
  void read(char* p, std::size_t n) {
    if (std::fread(p, 1, n, f_) != n) throw Stop("read error at byte " + std::to_string(pos_));
    if (!in_summary_) crc_data(p, n);
    else summary_crc_ = crc32(summary_crc_, p, n);
    pos_ += n;
  }
  void crc_data(const void* p, std::size_t n) { data_crc_ = crc32(data_crc_, p, n); }

  void schema(const Schema& s) {
    if (s.id == 0) throw Stop("schema id 0 is reserved");
    if (schemas_.insert(s.id).second && h_.on_schema) h_.on_schema(s);
  }
  void channel(const Channel& c) {
    if (c.schema_id != 0 && !schemas_.count(c.schema_id))
      throw Stop("channel " + std::to_string(c.id) + " ('" + c.topic + "') names schema " + std::to_string(c.schema_id) + " before it was defined");
    if (channels_.insert(c.id).second && h_.on_channel) h_.on_channel(c);
  }
  void message(const Message& m) {
    if (!channels_.count(m.channel_id)) throw Stop("message on channel " + std::to_string(m.channel_id) + " before the channel was defined");
    ++r_.messages;
    ++r_.channel_messages[m.channel_id];
    if (h_.on_message && !h_.on_message(m)) throw Stop("stopped by the reader after " + std::to_string(r_.messages) + " messages");
  }

  void handle(std::uint8_t op, std::uint64_t start, const std::string& head, const std::string& body) {
    bin::Cursor c(body);
    switch (static_cast<Opcode>(op)) {
      case Opcode::Header:
        r_.header_profile = c.str("header.profile");
        r_.header_library = c.str("header.library");
        return;
      case Opcode::Schema: {
        const Schema s = parse_schema(body);
        if (in_summary_) r_.summary_schemas[s.id] = s;
        else schema(s);
        return;
      }
      case Opcode::Channel: {
        const Channel ch = parse_channel(body);
        if (in_summary_) r_.summary_channels[ch.id] = ch;
        else channel(ch);
        return;
      }
      case Opcode::Message:
        if (in_summary_) throw Stop("message in the summary section");
        message(parse_message(body));
        return;
      case Opcode::Chunk: chunk(start, c); return;
      case Opcode::MessageIndex: {
        MessageIndex mi;
        mi.file_offset = start;
        mi.channel_id = c.get<std::uint16_t>("message_index.channel_id");
        const auto n = c.get<std::uint32_t>("message_index.records");
        bin::Cursor e(c.take(n, "message_index.records"));
        while (!e.done()) {
          const auto t = e.get<std::uint64_t>("message_index.time");
          mi.entries.emplace_back(t, e.get<std::uint64_t>("message_index.offset"));
        }
        r_.message_indexes.push_back(std::move(mi));
        return;
      }
      case Opcode::ChunkIndex: {
        ChunkIndex ci;
        ci.message_start_time = c.get<std::uint64_t>("chunk_index.message_start_time");
        ci.message_end_time = c.get<std::uint64_t>("chunk_index.message_end_time");
        ci.chunk_start_offset = c.get<std::uint64_t>("chunk_index.chunk_start_offset");
        ci.chunk_length = c.get<std::uint64_t>("chunk_index.chunk_length");
        ci.message_index_offsets = get_u64_map<std::uint16_t>(c, "chunk_index.message_index_offsets");
        ci.message_index_length = c.get<std::uint64_t>("chunk_index.message_index_length");
        ci.compression = c.str("chunk_index.compression");
        ci.compressed_size = c.get<std::uint64_t>("chunk_index.compressed_size");
        ci.uncompressed_size = c.get<std::uint64_t>("chunk_index.uncompressed_size");
        r_.chunk_indexes.push_back(std::move(ci));
        return;
      }
      case Opcode::Statistics: {
        Statistics s;
        s.message_count = c.get<std::uint64_t>("statistics.message_count");
        s.schema_count = c.get<std::uint16_t>("statistics.schema_count");
        s.channel_count = c.get<std::uint32_t>("statistics.channel_count");
        s.attachment_count = c.get<std::uint32_t>("statistics.attachment_count");
        s.metadata_count = c.get<std::uint32_t>("statistics.metadata_count");
        s.chunk_count = c.get<std::uint32_t>("statistics.chunk_count");
        s.message_start_time = c.get<std::uint64_t>("statistics.message_start_time");
        s.message_end_time = c.get<std::uint64_t>("statistics.message_end_time");
        s.channel_message_counts = get_u64_map<std::uint16_t>(c, "statistics.channel_message_counts");
        r_.statistics = std::move(s);
        return;
      }
      case Opcode::Metadata: {
        std::string name = c.str("metadata.name");
        r_.metadata[name] = get_map(c, "metadata.metadata");
        return;
      }
      case Opcode::MetadataIndex: {
        MetadataIndex mi;
        mi.offset = c.get<std::uint64_t>("metadata_index.offset");
        mi.length = c.get<std::uint64_t>("metadata_index.length");
        mi.name = c.str("metadata_index.name");
        r_.metadata_indexes.push_back(std::move(mi));
        return;
      }
      case Opcode::SummaryOffset: {
        SummaryOffset so;
        so.group_opcode = c.get<std::uint8_t>("summary_offset.group_opcode");
        so.group_start = c.get<std::uint64_t>("summary_offset.group_start");
        so.group_length = c.get<std::uint64_t>("summary_offset.group_length");
        r_.summary_offsets.push_back(so);
        return;
      }
      case Opcode::DataEnd: {
        // The data CRC covers every byte before this record.
        r_.data_section_crc = c.get<std::uint32_t>("data_end.data_section_crc");
        if (r_.data_section_crc != 0 && r_.data_section_crc != data_crc_before_)
          throw Stop("data section CRC mismatch (file says " + std::to_string(r_.data_section_crc) + ", bytes give " +
                     std::to_string(data_crc_before_) + ")");
        r_.has_data_end = true;
        in_summary_ = true;
        r_.summary_start = pos_;
        return;
      }
      case Opcode::Footer: {
        r_.has_footer = true;
        const auto ss = c.get<std::uint64_t>("footer.summary_start");
        const auto so = c.get<std::uint64_t>("footer.summary_offset_start");
        r_.summary_crc = c.get<std::uint32_t>("footer.summary_crc");
        // summary_crc_ now includes the 4 CRC bytes; recompute over what the spec covers.
        if (r_.summary_crc != 0 && r_.summary_crc != summary_crc_before_footer_crc(head, body))
          throw Stop("summary CRC mismatch");
        if (ss != 0 && ss != r_.summary_start) throw Stop("footer.summary_start " + std::to_string(ss) + " is not where the summary starts (" + std::to_string(r_.summary_start) + ")");
        r_.summary_start = ss;
        r_.summary_offset_start = so;
        return;
      }
      case Opcode::Attachment:
      case Opcode::AttachmentIndex:
        return;  // not written by dcalnet; valid records, skipped
    }
    // Unknown opcodes (e.g. 0x80+ user records) are skipped, as the specification asks readers to.
  }

  std::uint32_t summary_crc_before_footer_crc(const std::string& head, const std::string& body) const {
    std::uint32_t crc = summary_before_record_;
    crc = crc32(crc, head.data(), head.size());
    return crc32(crc, body.data(), body.size() - 4);
  }

  void chunk(std::uint64_t start, bin::Cursor& c) {
    if (in_summary_) throw Stop("chunk in the summary section");
    const auto t0 = c.get<std::uint64_t>("chunk.message_start_time");
    const auto t1 = c.get<std::uint64_t>("chunk.message_end_time");
    const auto usize = c.get<std::uint64_t>("chunk.uncompressed_size");
    const auto ucrc = c.get<std::uint32_t>("chunk.uncompressed_crc");
    const std::string comp = c.str("chunk.compression");
    const auto n = c.get<std::uint64_t>("chunk.records");
    const std::string_view packed = c.take(n, "chunk.records");
    std::string data;
    try {
      data = decompress(comp, packed, usize);
    } catch (const std::exception& e) {
      throw Stop(std::string("cannot decompress: ") + e.what());
    }
    if (ucrc != 0 && crc32(0, data.data(), data.size()) != ucrc) throw Stop("chunk CRC mismatch");
    // Parse everything first: a bad chunk delivers nothing.
    struct Inner { std::uint8_t op; std::string_view body; };
    std::vector<Inner> inner;
    bin::Cursor rc(data);
    while (!rc.done()) {
      const auto op = rc.get<std::uint8_t>("chunk record opcode");
      const auto len = rc.get<std::uint64_t>("chunk record length");
      inner.push_back({op, rc.take(len, "chunk record")});
      if (op != static_cast<std::uint8_t>(Opcode::Schema) && op != static_cast<std::uint8_t>(Opcode::Channel) &&
          op != static_cast<std::uint8_t>(Opcode::Message) && op < 0x80)
        throw Stop(opname(op) + " record inside a chunk");
    }
    std::vector<Schema> ss;
    std::vector<Channel> cs;
    std::vector<Message> ms;
    std::set<std::uint16_t> known_s = schemas_, known_c = channels_;
    for (const auto& in : inner) {
      try {
        if (in.op == static_cast<std::uint8_t>(Opcode::Schema)) known_s.insert(parse_schema(in.body).id);
        else if (in.op == static_cast<std::uint8_t>(Opcode::Channel)) {
          const Channel ch = parse_channel(in.body);
          if (ch.schema_id != 0 && !known_s.count(ch.schema_id)) throw Stop("channel names an undefined schema");
          known_c.insert(ch.id);
        } else if (in.op == static_cast<std::uint8_t>(Opcode::Message)) {
          const Message m = parse_message(in.body);
          if (!known_c.count(m.channel_id)) throw Stop("message on an undefined channel");
          if (m.log_time < t0 || m.log_time > t1) throw Stop("message log_time outside the chunk's time range");
        }
      } catch (const bin::Short& e) {
        throw Stop(std::string("corrupt record inside the chunk: ") + e.what());
      }
    }
    for (const auto& in : inner) {
      if (in.op == static_cast<std::uint8_t>(Opcode::Schema)) schema(parse_schema(in.body));
      else if (in.op == static_cast<std::uint8_t>(Opcode::Channel)) channel(parse_channel(in.body));
      else if (in.op == static_cast<std::uint8_t>(Opcode::Message)) message(parse_message(in.body));
    }
    ++r_.chunks;
    r_.chunk_offsets.push_back(start);
  }

  void cross_check() {
    if (!r_.statistics) return;
    const Statistics& s = *r_.statistics;
    if (s.message_count != r_.messages)
      throw Stop("summary says " + std::to_string(s.message_count) + " messages, the data section holds " + std::to_string(r_.messages));
    if (s.chunk_count != r_.chunks)
      throw Stop("summary says " + std::to_string(s.chunk_count) + " chunks, the data section holds " + std::to_string(r_.chunks));
    if (s.channel_message_counts != r_.channel_messages) throw Stop("summary's per-channel message counts differ from the data");
    if (!r_.chunk_indexes.empty() || r_.chunks > 0) {
      if (r_.chunk_indexes.size() != r_.chunk_offsets.size()) throw Stop("chunk index count differs from the chunks present");
      for (std::size_t i = 0; i < r_.chunk_offsets.size(); ++i)
        if (r_.chunk_indexes[i].chunk_start_offset != r_.chunk_offsets[i])
          throw Stop("chunk index " + std::to_string(i) + " points at byte " + std::to_string(r_.chunk_indexes[i].chunk_start_offset) +
                     ", the chunk is at " + std::to_string(r_.chunk_offsets[i]));
    }
  }

  std::filesystem::path path_;
  const ReadHandlers& h_;
  ReadResult& r_;
  std::FILE* f_ = nullptr;
  std::uint64_t size_ = 0, pos_ = 0;
  bool in_summary_ = false;
  std::uint32_t data_crc_ = 0, summary_crc_ = 0, data_crc_before_ = 0, summary_before_record_ = 0;
  std::set<std::uint16_t> schemas_, channels_;
};

}  // namespace

ReadResult read_file(const std::filesystem::path& path, const ReadHandlers& handlers) {
  ReadResult r;
  FileReader fr(path, handlers, r);
  try {
    fr.run();
  } catch (const Stop& e) {
    r.error = path.string() + ": " + e.what();
  } catch (const std::exception& e) {  // a handler's own exception, bad_alloc, ...
    r.error = path.string() + ": " + e.what();
  }
  return r;
}

std::string describe(const ReadResult& r) {
  std::string s = std::to_string(r.messages) + " messages on " + std::to_string(r.channel_messages.size()) + " channels in " +
                  std::to_string(r.chunks) + " chunks (" + std::to_string(r.valid_bytes) + " valid bytes)";
  if (!r.complete()) s += "; stopped: " + r.error;
  return s;
}

}  // namespace dcalnet::mcap
