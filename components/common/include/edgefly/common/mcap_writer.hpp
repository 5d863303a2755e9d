// A small MCAP writer (the mcap.dev file format; no Debian package of its C++ library exists).
// Writes what an indexed reader needs to seek, as the spec lays it out:
//
//   magic Header | Chunk MessageIndex* | Chunk MessageIndex* | ... | DataEnd
//   | Schema* Channel* Statistics ChunkIndex* (the summary) | SummaryOffset* | Footer magic
//
// Chunks hold the Schema, Channel and Message records, compressed (zstd) with the CRC32 of the
// uncompressed records; a MessageIndex per channel follows each chunk. DataEnd carries the CRC32 of
// every byte before it, the Footer the CRC32 of the summary. Memory is bounded: one chunk being
// filled and at most one being compressed and written by a background thread (a writer that finds
// both busy waits for the file). A chunk is closed when it reaches chunk_size_bytes or its oldest
// message is chunk_max_s old, and is on disk (handed to the kernel) when the next one starts, so a
// killed process leaves every closed chunk readable by a streaming reader (the index and summary
// are written by close(); an indexed reader needs them). No DDS, no ROS: bytes in, file out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace edgefly::mcap {

enum class Compression { kNone, kZstd };

/// "zstd" -> kZstd, "none" -> kNone; throws std::invalid_argument naming the value and the choices.
Compression compression_from_string(const std::string& name);
/// The name the file records in each chunk: "zstd" or "" (none), as the spec's well-known names.
const char* compression_name(Compression c);

struct WriterOptions {
  std::string profile = "ros2";          // Header.profile (the spec's well-known profile of the channels)
  std::string library = "edgefly";       // Header.library: who wrote the file
  Compression compression = Compression::kZstd;
  int zstd_level = 1;                    // fastest level: the recorder shares the cores with the loop
  std::size_t chunk_size_bytes = 1 << 20;  // uncompressed records per chunk (a larger message gets its own)
  double chunk_max_s = 1.0;              // a chunk whose oldest message is this old (log time) is closed
  int file_thread_nice = 10;             // the compressing thread's nice increment (Linux, per thread): on a
                                         // busy host it yields to the control loop's processes
};

struct WriterStats {
  std::uint64_t messages = 0;        // written into chunks
  std::uint64_t chunks = 0;          // on disk
  std::uint64_t bytes = 0;           // file size so far
  std::uint64_t refused_closed = 0;  // write() after close() (or after an I/O error)
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header. Throws std::runtime_error naming
  /// the path and errno's text if the file cannot be written.
  Writer(const std::string& path, const WriterOptions& options);
  /// Closes the file (as close()) if still open.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// A Schema record (id > 0); written into the current chunk and repeated in the summary.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A Channel record; schema_id 0 = none. Written into the current chunk and repeated in the summary.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Appends one message (times in ns since the Unix epoch). Thread-safe; copies `data`. Returns false,
  /// and counts it, once the writer is closed or has failed; throws std::invalid_argument for an unknown
  /// channel id.
  bool write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  /// Closes the current chunk if its oldest message is chunk_max_s older than now_ns (a quiet stream's
  /// messages still reach the disk within chunk_max_s of a call; call it about once a second).
  void tick(std::uint64_t now_ns);
  /// Closes the current chunk and returns once it is written.
  void flush();
  /// Writes the last chunk, DataEnd, the summary, the summary offsets, the Footer and the magic. Idempotent.
  void close();

  WriterStats stats() const;
  /// The first I/O error, "" if none. After one, writes are refused (counted) and close() writes nothing more.
  std::string error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::mcap
