// Compression and checksums of MCAP chunks: Debian's zlib (CRC-32, the spec's checksum), libzstd
// and liblz4's frame format (the spec's "lz4" is the LZ4 frame format, not raw blocks).
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <stdexcept>
#include <string>

#include "mcap/mcap.hpp"

namespace dcalnet::mcap {

std::string_view to_string(Opcode op) {
  switch (op) {
    case Opcode::Header: return "Header";
    case Opcode::Footer: return "Footer";
    case Opcode::Schema: return "Schema";
    case Opcode::Channel: return "Channel";
    case Opcode::Message: return "Message";
    case Opcode::Chunk: return "Chunk";
    case Opcode::MessageIndex: return "MessageIndex";
    case Opcode::ChunkIndex: return "ChunkIndex";
    case Opcode::Attachment: return "Attachment";
    case Opcode::AttachmentIndex: return "AttachmentIndex";
    case Opcode::Statistics: return "Statistics";
    case Opcode::Metadata: return "Metadata";
    case Opcode::MetadataIndex: return "MetadataIndex";
    case Opcode::SummaryOffset: return "SummaryOffset";
    case Opcode::DataEnd: return "DataEnd";
  }
  return "unknown";
}

std::optional<Compression> compression_from_string(std::string_view s) {
  if (s == "none") return Compression::None;
  if (s == "zstd") return Compression::Zstd;
  if (s == "lz4") return Compression::Lz4;
  return std::nullopt;
}
std::string_view to_string(Compression c) {
  switch (c) {
    case Compression::None: return "none";
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
  }
  return "none";
}
std::string_view chunk_compression_name(Compression c) { return c == Compression::None ? "" : to_string(c); }

std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t n) {
  const auto* p = static_cast<const Bytef*>(data);
  while (n > 0) {  // zlib takes uInt lengths
    const uInt k = n > (1u << 30) ? (1u << 30) : static_cast<uInt>(n);
    crc = static_cast<std::uint32_t>(::crc32(crc, p, k));
    p += k;
    n -= k;
  }
  return crc;
}

std::string compress(Compression c, std::string_view data) {
  std::string out;
  switch (c) {
    case Compression::None: return std::string(data);
    case Compression::Zstd: {
      out.resize(ZSTD_compressBound(data.size()));
      // Level 3: zstd's default; a recorder's chunk of ~1 MB compresses in a few ms.
      const std::size_t n = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), 3);
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Compression::Lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = data.size();
      out.resize(LZ4F_compressFrameBound(data.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data.data(), data.size(), &prefs);
      if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return out;
    }
  }
  return std::string(data);
}

std::string decompress(std::string_view compression, std::string_view data, std::uint64_t size) {
  if (compression.empty()) {
    if (data.size() != size) throw std::runtime_error("uncompressed chunk size differs from its header");
    return std::string(data);
  }
  // A corrupt header could claim any size: refuse more than 4 GiB (a chunk is ~1 MiB here).
  if (size > (std::uint64_t{1} << 32)) throw std::runtime_error("chunk claims " + std::to_string(size) + " bytes");
  std::string out(static_cast<std::size_t>(size), '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), data.data(), data.size());
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != size) throw std::runtime_error("zstd chunk decompressed to " + std::to_string(n) + " bytes, header says " + std::to_string(size));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::runtime_error("lz4: no context");
    std::size_t src_left = data.size(), dst_done = 0;
    const char* src = data.data();
    std::size_t ret = 1;
    while (src_left > 0 && ret != 0) {
      std::size_t dst_n = out.size() - dst_done, src_n = src_left;
      ret = LZ4F_decompress(ctx, out.data() + dst_done, &dst_n, src, &src_n, nullptr);
      if (LZ4F_isError(ret)) {
        LZ4F_freeDecompressionContext(ctx);
        throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(ret));
      }
      if (src_n == 0 && dst_n == 0) break;  // no progress: output full or input exhausted
      src += src_n;
      src_left -= src_n;
      dst_done += dst_n;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (ret != 0 || dst_done != size)
      throw std::runtime_error("lz4 chunk decompressed to " + std::to_string(dst_done) + " bytes, header says " + std::to_string(size));
    return out;
  }
  throw std::runtime_error("unknown chunk compression '" + std::string(compression) + "'");
}

}  // namespace dcalnet::mcap
