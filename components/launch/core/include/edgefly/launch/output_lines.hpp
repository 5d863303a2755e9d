// Turning a child's raw output bytes into whole lines for the prefixed console view, the readiness
// check and the failure tail. Pure (no I/O), so chunk boundaries and long lines are unit-tested.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace edgefly::launch {

/// Splits a byte stream into lines. A line longer than kMaxLineBytes is emitted in pieces, so a
/// process printing without newlines cannot grow the launcher's memory.
class LineSplitter {
 public:
  static constexpr std::size_t kMaxLineBytes = 16 * 1024;

  /// Complete lines in `chunk` (plus the carried-over start), without '\n' or a trailing '\r'.
  std::vector<std::string> feed(std::string_view chunk);
  /// The unterminated rest (at EOF), or empty.
  std::string flush();
  /// Bytes received since the last complete line: a readiness marker printed without '\n' counts.
  const std::string& partial() const { return partial_; }

 private:
  std::string partial_;
};

/// The last `capacity` lines of a process, shown when it dies.
class TailBuffer {
 public:
  explicit TailBuffer(std::size_t capacity) : capacity_(capacity) {}
  void push(std::string line);
  const std::deque<std::string>& lines() const { return lines_; }
  void clear() { lines_.clear(); }

 private:
  std::size_t capacity_;
  std::deque<std::string> lines_;
};

/// "name   | " padded to `width`; with `colour`, the name in one of six ANSI colours by `colour_index`.
std::string line_prefix(const std::string& name, std::size_t width, std::size_t colour_index, bool colour);

}  // namespace edgefly::launch
