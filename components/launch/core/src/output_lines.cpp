// Line splitting, tail buffer and console prefixes (see output_lines.hpp).
#include "edgefly/launch/output_lines.hpp"

#include <array>

namespace edgefly::launch {

namespace {
std::string strip_cr(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}
}  // namespace

std::vector<std::string> LineSplitter::feed(std::string_view chunk) {
  std::vector<std::string> lines;
  for (const char c : chunk) {
    if (c == '\n') {
      lines.push_back(strip_cr(std::move(partial_)));
      partial_.clear();
    } else {
      partial_ += c;
      if (partial_.size() >= kMaxLineBytes) {
        lines.push_back(std::move(partial_));
        partial_.clear();
      }
    }
  }
  return lines;
}

std::string LineSplitter::flush() {
  std::string rest = strip_cr(std::move(partial_));
  partial_.clear();
  return rest;
}

void TailBuffer::push(std::string line) {
  if (capacity_ == 0) return;
  if (lines_.size() == capacity_) lines_.pop_front();
  lines_.push_back(std::move(line));
}

std::string line_prefix(const std::string& name, std::size_t width, std::size_t colour_index, bool colour) {
  // Bright colours that read on dark and light terminals; red is left for the launcher's errors.
  static constexpr std::array<const char*, 6> kColours = {"\x1b[36m", "\x1b[32m", "\x1b[33m",
                                                          "\x1b[35m", "\x1b[34m", "\x1b[96m"};
  std::string padded = name;
  if (padded.size() < width) padded.append(width - padded.size(), ' ');
  if (!colour) return padded + " | ";
  return std::string(kColours[colour_index % kColours.size()]) + padded + " |\x1b[0m ";
}

}  // namespace edgefly::launch
