// The MCAP writer against a reader written from the specification (mcap_test_reader.hpp): round
// trip, every CRC, chunk boundaries, empty files, and what a killed writer leaves behind.
#include "edgefly/common/mcap_writer.hpp"

#include "mcap_test_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace edgefly::mcap {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("edgefly_mcap_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::vector<std::uint8_t> payload(std::size_t n, std::uint32_t seed) {
  std::vector<std::uint8_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>((seed * 2654435761u + i * 40503u) >> 7);
  return p;
}

struct Sent {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::vector<std::uint8_t> data;
};

// Writes `n` messages over two channels (sizes 1..max_size), returning what was sent.
std::vector<Sent> write_some(Writer& w, int n, std::size_t max_size, std::uint64_t t0 = 1'700'000'000'000'000'000ull) {
  const auto s = w.add_schema("pkg/msg/A", "ros2msg", "float64 x\n");
  const auto a = w.add_channel(s, "/a", "cdr", {{"offered_qos_profiles", "- depth: 1\n"}});
  const auto b = w.add_channel(s, "/b", "cdr");
  std::vector<Sent> sent;
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = i % 3 == 0 ? b : a;
    Sent m{ch, static_cast<std::uint32_t>(i), t0 + static_cast<std::uint64_t>(i) * 1'000'000, payload(1 + (i * 37) % max_size, i)};
    EXPECT_TRUE(w.write(m.channel, m.sequence, m.log_time, m.log_time - 5, m.data.data(), m.data.size()));
    sent.push_back(std::move(m));
  }
  return sent;
}

void expect_same(const std::vector<Sent>& sent, const std::vector<mcap_test::Message>& got) {
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(got[i].channel, sent[i].channel) << i;
    EXPECT_EQ(got[i].sequence, sent[i].sequence) << i;
    EXPECT_EQ(got[i].log_time, sent[i].log_time) << i;
    EXPECT_EQ(got[i].publish_time, sent[i].log_time - 5) << i;
    EXPECT_EQ(got[i].data, sent[i].data) << i;
  }
}

TEST(McapWriter, RoundTripThroughTheIndexAndTheStream) {
  for (const auto compression : {Compression::kZstd, Compression::kNone}) {
    const auto path = temp_path("roundtrip.mcap");
    std::vector<Sent> sent;
    {
      WriterOptions o;
      o.compression = compression;
      o.chunk_size_bytes = 4096;
      o.library = "edgefly-test";
      Writer w(path, o);
      sent = write_some(w, 500, 300);
      w.close();
      EXPECT_EQ(w.stats().messages, 500u);
      EXPECT_GT(w.stats().chunks, 10u);
      EXPECT_EQ(w.stats().bytes, fs::file_size(path));
    }
    const auto bytes = mcap_test::read_file(path);
    const auto f = mcap_test::read_indexed(bytes);
    EXPECT_EQ(f.profile, "ros2");
    EXPECT_EQ(f.library, "edgefly-test");
    expect_same(sent, f.messages);
    ASSERT_EQ(f.schemas.size(), 1u);
    EXPECT_EQ(f.schemas.at(1).name, "pkg/msg/A");
    EXPECT_EQ(f.schemas.at(1).encoding, "ros2msg");
    EXPECT_EQ(f.schemas.at(1).data, "float64 x\n");
    ASSERT_EQ(f.channels.size(), 2u);
    EXPECT_EQ(f.channels.at(1).topic, "/a");
    EXPECT_EQ(f.channels.at(1).encoding, "cdr");
    EXPECT_EQ(f.channels.at(1).metadata.at("offered_qos_profiles"), "- depth: 1\n");
    EXPECT_EQ(f.stats.messages, 500u);
    EXPECT_EQ(f.stats.counts.at(1) + f.stats.counts.at(2), 500u);
    EXPECT_EQ(f.stats.counts.at(2), 167u);  // i % 3 == 0
    EXPECT_EQ(f.stats.chunks, f.chunk_indexes.size());
    EXPECT_EQ(f.stats.start, sent.front().log_time);
    EXPECT_EQ(f.stats.end, sent.back().log_time);
    for (const auto& ci : f.chunk_indexes) EXPECT_EQ(ci.compression, compression_name(compression));
    const auto s = mcap_test::read_stream(bytes);
    EXPECT_TRUE(s.complete) << s.stopped;
    expect_same(sent, s.messages);
    fs::remove(path);
  }
}

TEST(McapWriter, EveryCrcCatchesACorruptByte) {
  const auto path = temp_path("crc.mcap");
  {
    WriterOptions o;
    o.chunk_size_bytes = 2048;
    Writer w(path, o);
    write_some(w, 200, 100);
  }
  const auto good = mcap_test::read_file(path);
  const auto f = mcap_test::read_indexed(good);  // positive control: the untouched file reads
  ASSERT_GT(f.chunk_indexes.size(), 2u);
  const auto& ci = f.chunk_indexes[1];
  // A byte inside a compressed chunk: zstd or the chunk CRC must refuse it.
  auto bad = good;
  bad[ci.offset + ci.length - 3] ^= 0x40;
  EXPECT_THROW(mcap_test::read_indexed(bad), std::runtime_error);
  EXPECT_FALSE(mcap_test::read_stream(bad).complete);
  // A byte in a message index (outside any chunk): only the data section CRC covers it.
  bad = good;
  bad[ci.index_offsets.begin()->second + 9 + 2 + 4 + 3] ^= 0x01;  // a log time's third byte
  try {
    mcap_test::read_indexed(bad);
    ADD_FAILURE() << "corrupt message index accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("data section CRC"), std::string::npos) << e.what();
  }
  // A byte in the summary (a channel's topic): the footer's summary CRC.
  bad = good;
  const std::string topic = "/b";
  const auto last = std::find_end(bad.begin(), bad.end(), topic.begin(), topic.end());
  ASSERT_GT(last - bad.begin(), static_cast<long>(f.chunk_indexes.back().offset));  // in the summary
  *(last + 1) = 'c';
  try {
    mcap_test::read_indexed(bad);
    ADD_FAILURE() << "corrupt summary accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary CRC"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

TEST(McapWriter, ChunksStayWithinTheLimitAndABigMessageGetsItsOwn) {
  const auto path = temp_path("chunks.mcap");
  constexpr std::size_t kLimit = 8192;
  {
    WriterOptions o;
    o.chunk_size_bytes = kLimit;
    o.chunk_max_s = 0;  // size only
    Writer w(path, o);
    const auto s = w.add_schema("pkg/msg/A", "ros2msg", "uint8[] d\n");
    const auto ch = w.add_channel(s, "/a", "cdr");
    for (int i = 0; i < 300; ++i) {
      const auto p = payload(i == 150 ? 3 * kLimit : 100, i);
      ASSERT_TRUE(w.write(ch, i, 1000 + i, 1000 + i, p.data(), p.size()));
    }
  }
  const auto f = mcap_test::read_indexed(mcap_test::read_file(path));
  ASSERT_EQ(f.messages.size(), 300u);
  std::size_t big_chunks = 0;
  for (const auto& ci : f.chunk_indexes) {
    if (ci.uncompressed_size > kLimit) {
      ++big_chunks;
      EXPECT_EQ(ci.start, 1150u);  // the big message, alone
      EXPECT_EQ(ci.end, 1150u);
    }
  }
  EXPECT_EQ(big_chunks, 1u);
  // 299 messages of 131 bytes in 8 KiB chunks: about 5 KB of overhead-free fill each.
  EXPECT_GE(f.chunk_indexes.size(), 299u * 131u / kLimit + 2);
  EXPECT_LE(f.chunk_indexes.size(), 299u * 131u / (kLimit - 131) + 4);
  fs::remove(path);
}

TEST(McapWriter, OldChunksCloseByLogTimeAndTick) {
  const auto path = temp_path("tick.mcap");
  WriterOptions o;
  o.chunk_max_s = 0.5;
  Writer w(path, o);
  const auto s = w.add_schema("pkg/msg/A", "ros2msg", "uint8 d\n");
  const auto ch = w.add_channel(s, "/a", "cdr");
  const std::uint8_t one = 1;
  const std::uint64_t t0 = 5'000'000'000ull;
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(w.write(ch, i, t0 + i * 100'000'000ull, 0, &one, 1));  // 10 Hz, 2 s
  w.flush();
  EXPECT_EQ(w.stats().chunks, 4u);  // closed at 0.5 s spans, then flush() writes the rest
  ASSERT_TRUE(w.write(ch, 20, t0 + 3'000'000'000ull, 0, &one, 1));
  w.tick(t0 + 3'100'000'000ull);  // younger than 0.5 s: stays open
  w.tick(t0 + 3'600'000'000ull);  // older: closed
  w.flush();                      // waits for it, adds nothing
  EXPECT_EQ(w.stats().chunks, 5u);
  w.close();
  EXPECT_EQ(mcap_test::read_indexed(mcap_test::read_file(path)).messages.size(), 21u);
  fs::remove(path);
}

TEST(McapWriter, EmptyRecordingsAreValidFiles) {
  for (const bool with_channels : {false, true}) {
    const auto path = temp_path("empty.mcap");
    {
      Writer w(path, WriterOptions{});
      if (with_channels) w.add_channel(w.add_schema("pkg/msg/A", "ros2msg", "uint8 d\n"), "/a", "cdr");
    }
    const auto bytes = mcap_test::read_file(path);
    const auto f = mcap_test::read_indexed(bytes);
    EXPECT_TRUE(f.messages.empty());
    EXPECT_EQ(f.stats.messages, 0u);
    EXPECT_EQ(f.stats.start, 0u);
    EXPECT_EQ(f.channels.size(), with_channels ? 1u : 0u);
    EXPECT_EQ(f.stats.counts.size(), with_channels ? 1u : 0u);
    EXPECT_TRUE(mcap_test::read_stream(bytes).complete);
    fs::remove(path);
  }
}

// A writer killed mid-recording: every chunk it had closed is on disk and reads back; the index is
// gone (the summary is written at close), so only a streaming reader gets the data.
TEST(McapWriter, AKilledWriterLeavesEveryClosedChunk) {
  const auto path = temp_path("killed.mcap");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    WriterOptions o;
    o.chunk_size_bytes = 4096;
    o.chunk_max_s = 0;
    Writer w(path, o);
    write_some(w, 300, 200);
    w.flush();                       // everything so far is on disk
    const std::uint8_t x = 7;
    w.write(1, 999, 1, 1, &x, 1);    // an open chunk that dies with the process
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const auto bytes = mcap_test::read_file(path);
  EXPECT_THROW(mcap_test::read_indexed(bytes), std::runtime_error);  // no footer, no summary
  const auto s = mcap_test::read_stream(bytes);
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.stopped, "no footer");
  EXPECT_EQ(s.messages.size(), 300u);  // all flushed messages, not the one in the open chunk
  EXPECT_EQ(s.channels.size(), 2u);
  // Cut in the middle: the chunks before the cut still read.
  auto cut = bytes;
  cut.resize(cut.size() / 2);
  const auto c = mcap_test::read_stream(cut);
  EXPECT_FALSE(c.complete);
  EXPECT_EQ(c.stopped.rfind("truncated record", 0), 0u) << c.stopped;
  EXPECT_GT(c.messages.size(), 50u);
  EXPECT_LT(c.messages.size(), 300u);
  for (std::size_t i = 0; i < c.messages.size(); ++i) EXPECT_EQ(c.messages[i].sequence, i);  // a prefix, in order
  fs::remove(path);
}

TEST(McapWriter, ConcurrentWritersLoseNothing) {
  const auto path = temp_path("threads.mcap");
  constexpr int kThreads = 4, kEach = 2000;
  {
    WriterOptions o;
    o.chunk_size_bytes = 16 * 1024;
    Writer w(path, o);
    const auto s = w.add_schema("pkg/msg/A", "ros2msg", "uint8[] d\n");
    std::vector<std::uint16_t> ch;
    for (int t = 0; t < kThreads; ++t) ch.push_back(w.add_channel(s, "/t" + std::to_string(t), "cdr"));
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        for (int i = 0; i < kEach; ++i) {
          const auto p = payload(50 + i % 200, t * kEach + i);
          w.write(ch[t], i, 1'000'000ull * i + t, 0, p.data(), p.size());
        }
      });
    for (auto& th : threads) th.join();
    w.close();
    const std::uint8_t x = 0;
    EXPECT_FALSE(w.write(ch[0], 0, 0, 0, &x, 1));
    EXPECT_EQ(w.stats().refused_closed, 1u);
  }
  const auto f = mcap_test::read_indexed(mcap_test::read_file(path));
  ASSERT_EQ(f.messages.size(), static_cast<std::size_t>(kThreads * kEach));
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(f.stats.counts.at(static_cast<std::uint16_t>(t + 1)), static_cast<std::uint64_t>(kEach));
    std::uint32_t next = 0;
    for (const auto& m : f.messages)
      if (m.channel == t + 1) {
        EXPECT_EQ(m.sequence, next++);
      }
  }
  fs::remove(path);
}

// The compressing thread runs niced, so it yields to the control loop on a busy host.
TEST(McapWriter, TheFileThreadIsNiced) {
  errno = 0;
  const int own = ::getpriority(PRIO_PROCESS, 0);
  ASSERT_EQ(errno, 0);
  if (own >= 19) GTEST_SKIP() << "the test runs at nice 19 already: a niced thread cannot be told apart";
  const auto nices = [] {
    std::vector<int> out;
    for (const auto& e : fs::directory_iterator("/proc/self/task")) {
      std::ifstream in(e.path() / "stat");
      std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::istringstream rest(stat.substr(stat.rfind(')') + 2));  // fields from 3 on (comm may hold spaces)
      std::string f;
      for (int i = 3; i <= 19 && rest >> f; ++i)
        if (i == 19) out.push_back(std::stoi(f));
    }
    return out;
  };
  const auto path = temp_path("nice.mcap");
  WriterOptions o;
  o.file_thread_nice = 7;
  Writer w(path, o);
  bool found = false;
  for (int i = 0; i < 100 && !found; ++i) {  // the thread sets its nice as it starts
    for (int n : nices()) found = found || n == std::min(19, own + 7);
    if (!found) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(found) << "no thread at nice " << std::min(19, own + 7);
  w.close();
  fs::remove(path);
}

TEST(McapWriter, BadArgumentsAndPaths) {
  EXPECT_THROW(Writer("/nonexistent-dir/x.mcap", WriterOptions{}), std::runtime_error);
  if (fs::exists("/dev/full")) {  // a full disk: the header's flush fails, named
    try {
      Writer w("/dev/full", WriterOptions{});
      ADD_FAILURE() << "writing to /dev/full succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full: No space left on device"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(compression_from_string("zstd"), Compression::kZstd);
  EXPECT_EQ(compression_from_string("none"), Compression::kNone);
  EXPECT_THROW(compression_from_string("lz4"), std::invalid_argument);
  const auto path = temp_path("args.mcap");
  Writer w(path, WriterOptions{});
  EXPECT_THROW(w.add_channel(3, "/a", "cdr"), std::invalid_argument);
  const std::uint8_t x = 0;
  EXPECT_THROW(w.write(1, 0, 0, 0, &x, 1), std::invalid_argument);
  w.close();
  fs::remove(path);
}

}  // namespace
}  // namespace edgefly::mcap
