// A minimal MCAP reader for the writer's unit tests, written from the mcap.dev specification alone
// (it shares no code with the writer): an indexed read (footer -> summary -> chunk indexes -> chunks
// and message indexes, every CRC checked) and a streaming read that recovers what it can of a
// truncated file. The ecosystem test reads real recordings with the official TypeScript reader.
#pragma once

#include <zlib.h>
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mcap_test {

using Bytes = std::vector<std::uint8_t>;

inline Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline std::uint32_t crc(const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint32_t>(::crc32(0, p, static_cast<uInt>(n)));
}

struct Cursor {
  const std::uint8_t* p;
  std::size_t n, i = 0;
  Cursor(const std::uint8_t* data, std::size_t size) : p(data), n(size) {}
  void need(std::size_t k) const {
    if (i + k > n) throw std::runtime_error("record field runs past its end");
  }
  std::uint64_t le(int bytes) {
    need(bytes);
    std::uint64_t v = 0;
    for (int b = 0; b < bytes; ++b) v |= std::uint64_t(p[i + b]) << (8 * b);
    i += bytes;
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const auto len = u32();
    need(len);
    std::string s(reinterpret_cast<const char*>(p + i), len);
    i += len;
    return s;
  }
  Bytes bytes(std::size_t len) {
    need(len);
    Bytes b(p + i, p + i + len);
    i += len;
    return b;
  }
  bool done() const { return i == n; }
};

struct Message {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  Bytes data;
};
struct Channel {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};
struct Schema {
  std::uint16_t id;
  std::string name, encoding, data;
};
struct ChunkIndex {
  std::uint64_t start, end, offset, length, index_length, compressed_size, uncompressed_size;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  std::string compression;
};
struct Statistics {
  std::uint64_t messages = 0;
  std::uint16_t schemas = 0;
  std::uint32_t channels = 0, attachments = 0, metadata = 0, chunks = 0;
  std::uint64_t start = 0, end = 0;
  std::map<std::uint16_t, std::uint64_t> counts;
};

struct File {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  Statistics stats;
  std::vector<Message> messages;  // in file order
  std::size_t chunks = 0;
  bool complete = false;          // streaming read: reached the footer and the closing magic
  std::string stopped;            // streaming read: why it stopped early ("" if complete)
};

inline const std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

inline Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  s.data = c.str();
  return s;
}
inline Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.encoding = c.str();
  const auto len = c.u32();
  const std::size_t end = c.i + len;
  while (c.i < end) {
    auto k = c.str();
    ch.metadata[k] = c.str();
  }
  return ch;
}

// The records of a chunk: decompressed, CRC checked; calls on(op, body cursor, offset in records).
template <class F>
void chunk_records(Cursor c, F&& on) {
  c.u64();  // start
  c.u64();  // end
  const auto uncompressed_size = c.u64();
  const auto uncompressed_crc = c.u32();
  const auto compression = c.str();
  const auto size = c.u64();
  Bytes body = c.bytes(size);
  Bytes records;
  if (compression == "zstd") {
    records.resize(uncompressed_size);
    const auto n = ZSTD_decompress(records.data(), records.size(), body.data(), body.size());
    if (ZSTD_isError(n) || n != uncompressed_size) throw std::runtime_error("chunk does not decompress");
  } else if (compression.empty()) {
    records = body;
  } else {
    throw std::runtime_error("unknown compression " + compression);
  }
  if (records.size() != uncompressed_size) throw std::runtime_error("chunk size mismatch");
  if (uncompressed_crc != 0 && crc(records.data(), records.size()) != uncompressed_crc)
    throw std::runtime_error("chunk CRC mismatch");
  Cursor r(records.data(), records.size());
  while (!r.done()) {
    const std::size_t at = r.i;
    const auto op = r.u8();
    const auto len = r.u64();
    r.need(len);
    on(op, Cursor(r.p + r.i, len), at);
    r.i += len;
  }
}

inline Message parse_message(Cursor c) {
  Message m;
  m.channel = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.bytes(c.n - c.i);
  return m;
}

/// Indexed read: everything reached through the footer, summary and indexes, all CRCs checked.
/// Throws std::runtime_error naming the first problem.
inline File read_indexed(const Bytes& f) {
  File out;
  if (f.size() < 8 + 9 + 8 + 20 + 9 + 8 || std::memcmp(f.data(), kMagic, 8) != 0 ||
      std::memcmp(f.data() + f.size() - 8, kMagic, 8) != 0)
    throw std::runtime_error("magic missing at an end");
  Cursor h(f.data() + 8, f.size() - 8);
  if (h.u8() != 0x01) throw std::runtime_error("no Header record first");
  const auto hlen = h.u64();
  Cursor hb(f.data() + 8 + 9, hlen);
  out.profile = hb.str();
  out.library = hb.str();
  const std::size_t footer_at = f.size() - 8 - 29;
  Cursor ft(f.data() + footer_at, 29);
  if (ft.u8() != 0x02 || ft.u64() != 20) throw std::runtime_error("no Footer record last");
  const auto summary_start = ft.u64();
  const auto summary_offset_start = ft.u64();
  const auto summary_crc = ft.u32();
  if (summary_start == 0) throw std::runtime_error("no summary");
  if (summary_crc != crc(f.data() + summary_start, footer_at + 1 + 8 + 16 - summary_start))
    throw std::runtime_error("summary CRC mismatch");
  // DataEnd just before the summary: the CRC of every byte before it.
  const std::size_t data_end_at = summary_start - 13;
  Cursor de(f.data() + data_end_at, 13);
  if (de.u8() != 0x0F || de.u64() != 4) throw std::runtime_error("no DataEnd before the summary");
  const auto data_crc = de.u32();
  if (data_crc != 0 && data_crc != crc(f.data(), data_end_at)) throw std::runtime_error("data section CRC mismatch");
  // Summary records, grouped by opcode, and the summary offsets pointing at each group.
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;  // op -> first offset, end
  Cursor s(f.data(), summary_offset_start);
  s.i = summary_start;
  std::uint8_t last_op = 0;
  bool have_stats = false;
  while (s.i < summary_offset_start) {
    const std::size_t at = s.i;
    const auto op = s.u8();
    const auto len = s.u64();
    s.need(len);
    Cursor body(f.data() + s.i, len);
    if (op != last_op && groups.count(op)) throw std::runtime_error("summary records not grouped by opcode");
    if (!groups.count(op)) groups[op] = {at, at};
    groups[op].second = s.i + len;
    last_op = op;
    switch (op) {
      case 0x03: { auto sc = parse_schema(body); out.schemas[sc.id] = sc; break; }
      case 0x04: { auto ch = parse_channel(body); out.channels[ch.id] = ch; break; }
      case 0x0B: {
        if (have_stats) throw std::runtime_error("two Statistics records");
        have_stats = true;
        auto& st = out.stats;
        st.messages = body.u64();
        st.schemas = body.u16();
        st.channels = body.u32();
        st.attachments = body.u32();
        st.metadata = body.u32();
        st.chunks = body.u32();
        st.start = body.u64();
        st.end = body.u64();
        const auto l = body.u32();
        const std::size_t end = body.i + l;
        while (body.i < end) {
          const auto id = body.u16();
          st.counts[id] = body.u64();
        }
        break;
      }
      case 0x08: {
        ChunkIndex ci;
        ci.start = body.u64();
        ci.end = body.u64();
        ci.offset = body.u64();
        ci.length = body.u64();
        const auto l = body.u32();
        const std::size_t end = body.i + l;
        while (body.i < end) {
          const auto id = body.u16();
          ci.index_offsets[id] = body.u64();
        }
        ci.index_length = body.u64();
        ci.compression = body.str();
        ci.compressed_size = body.u64();
        ci.uncompressed_size = body.u64();
        out.chunk_indexes.push_back(ci);
        break;
      }
      default: throw std::runtime_error("unexpected record in the summary: op " + std::to_string(op));
    }
    s.i += len;
  }
  Cursor so(f.data(), footer_at);
  so.i = summary_offset_start;
  std::size_t offsets_seen = 0;
  while (so.i < footer_at) {
    if (so.u8() != 0x0E || so.u64() != 17) throw std::runtime_error("summary offset section holds another record");
    const auto op = so.u8();
    const auto start = so.u64();
    const auto length = so.u64();
    if (!groups.count(op) || groups[op].first != start || groups[op].second - groups[op].first != length)
      throw std::runtime_error("summary offset of op " + std::to_string(op) + " does not match its group");
    ++offsets_seen;
  }
  if (offsets_seen != groups.size()) throw std::runtime_error("a summary group has no summary offset");
  // Chunks through their indexes; messages through the message indexes.
  for (const auto& ci : out.chunk_indexes) {
    Cursor c(f.data(), f.size());
    c.i = ci.offset;
    if (c.u8() != 0x06) throw std::runtime_error("chunk index does not point at a chunk");
    const auto len = c.u64();
    if (9 + len != ci.length) throw std::runtime_error("chunk index length mismatch");
    std::map<std::uint64_t, Message> by_offset;
    chunk_records(Cursor(f.data() + ci.offset + 9, len), [&](std::uint8_t op, Cursor body, std::size_t at) {
      if (op == 0x05) by_offset[at] = parse_message(body);
      if (op == 0x03) out.schemas.emplace(parse_schema(body).id, parse_schema(body));
      if (op == 0x04) out.channels.emplace(parse_channel(body).id, parse_channel(body));
    });
    std::size_t indexed = 0;
    for (const auto& [ch, off] : ci.index_offsets) {
      Cursor mi(f.data(), f.size());
      mi.i = off;
      if (mi.u8() != 0x07) throw std::runtime_error("message index offset does not point at a message index");
      mi.u64();
      if (mi.u16() != ch) throw std::runtime_error("message index of another channel");
      const auto l = mi.u32();
      std::uint64_t prev = 0;
      for (std::size_t k = 0; k < l / 16; ++k) {
        const auto t = mi.u64();
        const auto o = mi.u64();
        if (t < prev) throw std::runtime_error("message index not sorted by log time");
        prev = t;
        auto it = by_offset.find(o);
        if (it == by_offset.end() || it->second.channel != ch || it->second.log_time != t)
          throw std::runtime_error("message index entry does not point at its message");
        if (t < ci.start || t > ci.end) throw std::runtime_error("message outside its chunk's time range");
        ++indexed;
      }
    }
    if (indexed != by_offset.size()) throw std::runtime_error("a message in a chunk is not indexed");
    for (auto& [o, m] : by_offset) out.messages.push_back(std::move(m));
    ++out.chunks;
  }
  return out;
}

/// Streaming read from the start, as a reader recovering a file a killed writer left: every record
/// up to the first incomplete one. Chunks must be whole and pass their CRC to count.
inline File read_stream(const Bytes& f) {
  File out;
  if (f.size() < 8 || std::memcmp(f.data(), kMagic, 8) != 0) {
    out.stopped = "no leading magic";
    return out;
  }
  Cursor c(f.data(), f.size());
  c.i = 8;
  while (c.i < f.size()) {
    if (f.size() - c.i < 9) {
      out.stopped = "truncated record prefix";
      return out;
    }
    const auto op = c.u8();
    const auto len = c.u64();
    if (f.size() - c.i < len) {
      out.stopped = "truncated record (op " + std::to_string(op) + ")";
      return out;
    }
    Cursor body(f.data() + c.i, len);
    try {
      if (op == 0x01) {
        out.profile = body.str();
        out.library = body.str();
      } else if (op == 0x06) {
        chunk_records(body, [&](std::uint8_t rop, Cursor rb, std::size_t) {
          if (rop == 0x05) out.messages.push_back(parse_message(rb));
          if (rop == 0x03) out.schemas.emplace(parse_schema(rb).id, parse_schema(rb));
          if (rop == 0x04) out.channels.emplace(parse_channel(rb).id, parse_channel(rb));
        });
        ++out.chunks;
      } else if (op == 0x02) {
        c.i += len;
        out.complete = f.size() - c.i == 8 && std::memcmp(f.data() + c.i, kMagic, 8) == 0;
        if (!out.complete) out.stopped = "no closing magic after the footer";
        return out;
      }
    } catch (const std::exception& e) {
      out.stopped = e.what();
      return out;
    }
    c.i += len;
  }
  out.stopped = "no footer";
  return out;
}

}  // namespace mcap_test
