// MCAP writer (see mcap_writer.hpp). Record layouts follow the mcap.dev specification, section
// "Records"; all integers little-endian, strings and maps uint32-length-prefixed.
#include "edgefly/common/mcap_writer.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace edgefly::mcap {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};
constexpr std::size_t kRecordPrefix = 1 + 8;         // opcode + uint64 content length
constexpr std::size_t kMessageHeader = 2 + 4 + 8 + 8;  // channel, sequence, log time, publish time

// Little-endian serialization into a growing byte buffer.
struct Bytes {
  std::vector<std::uint8_t> b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
  void u32(std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
  void u64(std::uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i))); }
  void raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void str_map(const std::map<std::string, std::string>& m) {
    std::size_t len = 0;
    for (const auto& [k, v] : m) len += 4 + k.size() + 4 + v.size();
    u32(static_cast<std::uint32_t>(len));
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
  }
  // Starts a record: opcode and a length placeholder; end_record() fills the length in.
  std::size_t begin_record(std::uint8_t op) {
    u8(op);
    const std::size_t at = b.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) {
    const std::uint64_t len = b.size() - at - 8;
    for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(len >> (8 * i));
  }
  void clear() { b.clear(); }
};

std::uint32_t crc32_of(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  // zlib's crc32 is the CRC-32 (IEEE 802.3) the spec uses; it takes uInt lengths.
  while (n > 0) {
    const auto step = static_cast<uInt>(std::min<std::size_t>(n, std::numeric_limits<uInt>::max()));
    crc = static_cast<std::uint32_t>(::crc32(crc, p, step));
    p += step;
    n -= step;
  }
  return crc;
}

struct SchemaRec {
  std::uint16_t id;
  std::string name, encoding, data;
};
struct ChannelRec {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};
struct ChunkIndexRec {
  std::uint64_t start_ns, end_ns, offset, length;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  std::uint64_t index_length, compressed_size, uncompressed_size;
};

void put_schema(Bytes& out, const SchemaRec& s) {
  const auto at = out.begin_record(kSchema);
  out.u16(s.id);
  out.str(s.name);
  out.str(s.encoding);
  out.str(s.data);  // uint32 length-prefixed bytes: the same layout as a string
  out.end_record(at);
}

void put_channel(Bytes& out, const ChannelRec& c) {
  const auto at = out.begin_record(kChannel);
  out.u16(c.id);
  out.u16(c.schema_id);
  out.str(c.topic);
  out.str(c.encoding);
  out.str_map(c.metadata);
  out.end_record(at);
}

// The records of one chunk being filled: Schema/Channel/Message records, uncompressed, and per
// channel the (log time, offset) of each of its messages. Cleared, not freed, between chunks.
struct Chunk {
  Bytes records;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;  // by channel id
  std::uint64_t start_ns = 0, end_ns = 0;
  std::uint64_t messages = 0;
  void clear() {
    records.clear();
    for (auto& v : index) v.clear();
    start_ns = end_ns = 0;
    messages = 0;
  }
  bool empty() const { return records.b.empty(); }
};

}  // namespace

Compression compression_from_string(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "none") return Compression::kNone;
  throw std::invalid_argument("mcap compression '" + name + "': use zstd or none");
}

const char* compression_name(Compression c) { return c == Compression::kZstd ? "zstd" : ""; }

struct Writer::Impl {
  WriterOptions opt;
  std::string path;
  std::FILE* file = nullptr;

  // ---- the append side, guarded by mutex
  mutable std::mutex mutex;
  std::condition_variable cv;
  Chunk active, pending;   // pending: handed to the file thread while pending_full
  bool pending_full = false;
  bool closed = false;
  bool stop = false;
  std::vector<SchemaRec> schemas;
  std::vector<ChannelRec> channels;              // index = id - 1
  std::vector<std::uint64_t> channel_counts;     // index = id - 1
  std::uint64_t messages = 0, refused = 0;
  std::uint64_t first_ns = 0, last_ns = 0;
  std::string error_text;
  std::uint64_t chunks_written = 0, bytes_written = 0;  // mirrors of the file side, for stats()

  // ---- the file side: only the file thread touches these while it runs, close() after it stopped
  std::uint64_t offset = 0;
  std::uint32_t data_crc = 0;
  std::vector<ChunkIndexRec> chunk_indexes;
  Bytes out;                          // one record (or a group) on its way to the file
  std::vector<std::uint8_t> compressed;
  ZSTD_CCtx* zstd = nullptr;
  std::thread file_thread;

  bool put(const std::uint8_t* p, std::size_t n, std::uint32_t* crc) {
    if (n > 0 && std::fwrite(p, 1, n, file) != n) return fail("write");
    offset += n;
    if (crc) *crc = crc32_of(*crc, p, n);
    return true;
  }
  bool put(const Bytes& b, std::uint32_t* crc) { return put(b.b.data(), b.b.size(), crc); }
  bool fail(const char* what) {
    std::lock_guard<std::mutex> lock(mutex);
    if (error_text.empty()) error_text = std::string(what) + " " + path + ": " + std::strerror(errno);
    return false;
  }
  bool failed() const {
    std::lock_guard<std::mutex> lock(mutex);
    return !error_text.empty();
  }

  // The file thread: writes each pending chunk, then hands the buffer back.
  void file_loop() {
    if (opt.file_thread_nice > 0) {
      // Background work: lower this thread only (Linux applies nice per thread). Best effort: a
      // failure leaves it at the process's priority.
      const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
      errno = 0;
      const int now = ::getpriority(PRIO_PROCESS, tid);
      if (errno == 0) ::setpriority(PRIO_PROCESS, tid, std::min(19, now + opt.file_thread_nice));
    }
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      cv.wait(lock, [&] { return pending_full || stop; });
      if (pending_full) {
        lock.unlock();
        const bool ok = !failed() && write_chunk(pending);
        lock.lock();
        if (ok) {
          ++chunks_written;
          bytes_written = offset;
        }
        pending.clear();
        pending_full = false;
        cv.notify_all();
        continue;
      }
      if (stop) return;
    }
  }

  // Chunk, then one MessageIndex per channel that has messages in it; flushed to the kernel.
  bool write_chunk(Chunk& c) {
    const auto& rec = c.records.b;
    const std::uint32_t records_crc = crc32_of(0, rec.data(), rec.size());
    const std::uint8_t* body = rec.data();
    std::size_t body_size = rec.size();
    if (opt.compression == Compression::kZstd && !rec.empty()) {
      compressed.resize(ZSTD_compressBound(rec.size()));
      const std::size_t n = ZSTD_compressCCtx(zstd, compressed.data(), compressed.size(), rec.data(), rec.size(),
                                              opt.zstd_level);
      if (ZSTD_isError(n)) {
        std::lock_guard<std::mutex> lock(mutex);
        if (error_text.empty()) error_text = std::string("zstd: ") + ZSTD_getErrorName(n);
        return false;
      }
      body = compressed.data();
      body_size = n;
    }
    ChunkIndexRec ci{};
    ci.start_ns = c.messages ? c.start_ns : 0;
    ci.end_ns = c.messages ? c.end_ns : 0;
    ci.offset = offset;
    ci.uncompressed_size = rec.size();
    ci.compressed_size = body_size;
    const std::string comp = rec.empty() ? "" : compression_name(opt.compression);
    out.clear();
    const auto at = out.begin_record(kChunk);
    out.u64(ci.start_ns);
    out.u64(ci.end_ns);
    out.u64(rec.size());
    out.u32(records_crc);
    out.str(comp);
    out.u64(body_size);
    // The records follow; the record length counts them.
    const std::uint64_t len = out.b.size() - at - 8 + body_size;
    for (int i = 0; i < 8; ++i) out.b[at + i] = static_cast<std::uint8_t>(len >> (8 * i));
    if (!put(out, &data_crc) || !put(body, body_size, &data_crc)) return false;
    ci.length = offset - ci.offset;
    const std::uint64_t index_start = offset;
    for (std::size_t ch = 0; ch < c.index.size(); ++ch) {
      auto& entries = c.index[ch];
      if (entries.empty()) continue;
      // Log times of one channel can interleave by a few microseconds across DDS threads: sort
      // (insertion sort: already nearly in order, and no allocation).
      for (std::size_t i = 1; i < entries.size(); ++i)
        for (std::size_t j = i; j > 0 && entries[j - 1].first > entries[j].first; --j) std::swap(entries[j - 1], entries[j]);
      out.clear();
      const auto mi = out.begin_record(kMessageIndex);
      out.u16(static_cast<std::uint16_t>(ch + 1));
      out.u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, off] : entries) {
        out.u64(t);
        out.u64(off);
      }
      out.end_record(mi);
      ci.index_offsets[static_cast<std::uint16_t>(ch + 1)] = offset;
      if (!put(out, &data_crc)) return false;
    }
    ci.index_length = offset - index_start;
    if (std::fflush(file) != 0) return fail("flush");
    chunk_indexes.push_back(std::move(ci));
    return true;
  }

  // Under mutex: hands the active chunk to the file thread (waiting while it is busy with the last).
  void rotate(std::unique_lock<std::mutex>& lock) {
    if (active.empty()) return;
    cv.wait(lock, [&] { return !pending_full; });
    std::swap(active, pending);
    pending_full = true;
    active.clear();
    if (active.index.size() < channels.size()) active.index.resize(channels.size());
    cv.notify_all();
  }

  void write_summary() {
    // DataEnd closes the data section with the CRC of every byte before it (magic and Header
    // included, as the spec's clarification of data_section_crc and the reference writers do).
    out.clear();
    const auto de = out.begin_record(kDataEnd);
    out.u32(data_crc);
    out.end_record(de);
    if (!put(out, nullptr)) return;
    const std::uint64_t summary_start = offset;
    std::uint32_t summary_crc = 0;
    struct Group {
      std::uint8_t op;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t op, const Bytes& b) {
      if (b.b.empty()) return true;
      groups.push_back({op, offset, b.b.size()});
      return put(b, &summary_crc);
    };
    Bytes g;
    for (const auto& s : schemas) put_schema(g, s);
    if (!group(kSchema, g)) return;
    g.clear();
    for (const auto& c : channels) put_channel(g, c);
    if (!group(kChannel, g)) return;
    g.clear();
    {
      const auto at = g.begin_record(kStatistics);
      g.u64(messages);
      g.u16(static_cast<std::uint16_t>(schemas.size()));
      g.u32(static_cast<std::uint32_t>(channels.size()));
      g.u32(0);  // attachments
      g.u32(0);  // metadata records
      g.u32(static_cast<std::uint32_t>(chunk_indexes.size()));
      g.u64(first_ns);
      g.u64(last_ns);
      g.u32(static_cast<std::uint32_t>(channels.size() * 10));
      for (std::size_t i = 0; i < channels.size(); ++i) {
        g.u16(channels[i].id);
        g.u64(channel_counts[i]);
      }
      g.end_record(at);
    }
    if (!group(kStatistics, g)) return;
    g.clear();
    for (const auto& ci : chunk_indexes) {
      const auto at = g.begin_record(kChunkIndex);
      g.u64(ci.start_ns);
      g.u64(ci.end_ns);
      g.u64(ci.offset);
      g.u64(ci.length);
      g.u32(static_cast<std::uint32_t>(ci.index_offsets.size() * 10));
      for (const auto& [ch, off] : ci.index_offsets) {
        g.u16(ch);
        g.u64(off);
      }
      g.u64(ci.index_length);
      g.str(ci.uncompressed_size ? compression_name(opt.compression) : "");
      g.u64(ci.compressed_size);
      g.u64(ci.uncompressed_size);
      g.end_record(at);
    }
    if (!group(kChunkIndex, g)) return;
    const std::uint64_t summary_offset_start = offset;
    g.clear();
    for (const auto& gr : groups) {
      const auto at = g.begin_record(kSummaryOffset);
      g.u8(gr.op);
      g.u64(gr.start);
      g.u64(gr.length);
      g.end_record(at);
    }
    if (!put(g, &summary_crc)) return;
    // Footer: its CRC covers the summary through the footer's own summary_offset_start field.
    out.clear();
    out.u8(kFooter);
    out.u64(8 + 8 + 4);  // the footer's length is fixed, and inside its own CRC
    out.u64(summary_start);
    out.u64(summary_offset_start);
    summary_crc = crc32_of(summary_crc, out.b.data(), out.b.size());
    out.u32(summary_crc);
    if (!put(out, nullptr) || !put(kMagic, sizeof kMagic, nullptr)) return;
    if (std::fflush(file) != 0) fail("flush");
  }
};

Writer::Writer(const std::string& path, const WriterOptions& options) : impl_(std::make_unique<Impl>()) {
  auto& d = *impl_;
  d.opt = options;
  d.path = path;
  if (d.opt.chunk_size_bytes == 0) throw std::invalid_argument("mcap chunk_size_bytes must be > 0");
  d.file = std::fopen(path.c_str(), "wb");
  if (!d.file) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  if (d.opt.compression == Compression::kZstd) {
    d.zstd = ZSTD_createCCtx();
    if (!d.zstd) {
      std::fclose(d.file);
      throw std::runtime_error("zstd: cannot create a compression context");
    }
  }
  d.active.records.b.reserve(d.opt.chunk_size_bytes + 64 * 1024);
  d.pending.records.b.reserve(d.opt.chunk_size_bytes + 64 * 1024);
  d.out.clear();
  d.out.raw(kMagic, sizeof kMagic);
  const auto at = d.out.begin_record(kHeader);
  d.out.str(d.opt.profile);
  d.out.str(d.opt.library);
  d.out.end_record(at);
  bool ok = d.put(d.out, &d.data_crc);
  if (ok && std::fflush(d.file) != 0) ok = d.fail("flush");
  if (!ok) {
    const std::string e = d.error_text;
    std::fclose(d.file);
    if (d.zstd) ZSTD_freeCCtx(d.zstd);
    throw std::runtime_error(e.empty() ? "cannot write " + path : e);
  }
  d.bytes_written = d.offset;
  d.file_thread = std::thread([this] { impl_->file_loop(); });
}

Writer::~Writer() {
  close();
  if (impl_->zstd) ZSTD_freeCCtx(impl_->zstd);
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  auto& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mutex);
  if (d.schemas.size() >= 0xFFFF) throw std::length_error("mcap: too many schemas");
  SchemaRec s{static_cast<std::uint16_t>(d.schemas.size() + 1), name, encoding, data};
  put_schema(d.active.records, s);
  d.schemas.push_back(std::move(s));
  return d.schemas.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& encoding,
                                  const std::map<std::string, std::string>& metadata) {
  auto& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mutex);
  if (schema_id > d.schemas.size())
    throw std::invalid_argument("mcap: channel " + topic + " names schema " + std::to_string(schema_id) +
                                ", which was not added");
  if (d.channels.size() >= 0xFFFF) throw std::length_error("mcap: too many channels");
  ChannelRec c{static_cast<std::uint16_t>(d.channels.size() + 1), schema_id, topic, encoding, metadata};
  put_channel(d.active.records, c);
  d.channels.push_back(std::move(c));
  d.channel_counts.push_back(0);
  d.active.index.resize(d.channels.size());
  return d.channels.back().id;
}

bool Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size) {
  auto& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mutex);
  if (d.closed || !d.error_text.empty()) {
    ++d.refused;
    return false;
  }
  if (channel_id == 0 || channel_id > d.channels.size())
    throw std::invalid_argument("mcap: write to channel " + std::to_string(channel_id) + ", which was not added");
  // A message that would push a non-empty chunk past the limit starts the next one.
  if (!d.active.empty() && d.active.records.b.size() + kRecordPrefix + kMessageHeader + size > d.opt.chunk_size_bytes)
    d.rotate(lock);
  auto& c = d.active;
  const std::uint64_t at = c.records.b.size();
  const auto rec = c.records.begin_record(kMessage);
  c.records.u16(channel_id);
  c.records.u32(sequence);
  c.records.u64(log_time_ns);
  c.records.u64(publish_time_ns);
  c.records.raw(data, size);
  c.records.end_record(rec);
  c.index[channel_id - 1].emplace_back(log_time_ns, at);
  if (c.messages == 0 || log_time_ns < c.start_ns) c.start_ns = log_time_ns;
  if (c.messages == 0 || log_time_ns > c.end_ns) c.end_ns = log_time_ns;
  ++c.messages;
  if (d.messages == 0 || log_time_ns < d.first_ns) d.first_ns = log_time_ns;
  if (d.messages == 0 || log_time_ns > d.last_ns) d.last_ns = log_time_ns;
  ++d.messages;
  ++d.channel_counts[channel_id - 1];
  // Full (a message larger than a chunk gets a chunk of its own), or spanning chunk_max_s.
  if (c.records.b.size() >= d.opt.chunk_size_bytes ||
      (d.opt.chunk_max_s > 0 && static_cast<double>(c.end_ns - c.start_ns) >= d.opt.chunk_max_s * 1e9))
    d.rotate(lock);
  return true;
}

void Writer::tick(std::uint64_t now_ns) {
  auto& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mutex);
  if (d.closed || d.active.messages == 0 || d.opt.chunk_max_s <= 0) return;
  if (now_ns > d.active.start_ns && static_cast<double>(now_ns - d.active.start_ns) >= d.opt.chunk_max_s * 1e9)
    d.rotate(lock);
}

void Writer::flush() {
  auto& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mutex);
  if (!d.file_thread.joinable()) return;
  d.rotate(lock);
  d.cv.wait(lock, [&] { return !d.pending_full; });
}

void Writer::close() {
  auto& d = *impl_;
  {
    std::unique_lock<std::mutex> lock(d.mutex);
    if (d.closed) return;
    d.closed = true;
    d.rotate(lock);
    d.cv.wait(lock, [&] { return !d.pending_full; });
    d.stop = true;
    d.cv.notify_all();
  }
  if (d.file_thread.joinable()) d.file_thread.join();
  if (!d.failed()) d.write_summary();
  std::fclose(d.file);
  d.file = nullptr;
  std::lock_guard<std::mutex> lock(d.mutex);
  d.bytes_written = d.offset;
}

WriterStats Writer::stats() const {
  const auto& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mutex);
  return {d.messages, d.chunks_written, d.bytes_written, d.refused};
}

std::string Writer::error() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->error_text;
}

}  // namespace edgefly::mcap
