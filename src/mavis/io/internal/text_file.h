#pragma once

// Whole-file reads and writes for the text and binary formats of io: one read, then parsing from
// memory, which is several times faster than std::getline and gives byte offsets for binary
// errors.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace mavis::io::internal {

// Throws InputError(path, 0, "cannot open file") when the file cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

// Creates or truncates `path`; throws InputError(path, 0, ...) when it cannot be written.
void WriteWholeFile(const std::filesystem::path& path, std::string_view content);

// Calls f(line, line_no) for every '\n'-terminated line of `text` (1-based numbers; a last line
// without '\n' counts). A '\r' before '\n' stays in `line`: FieldReader ignores it.
template <typename F>
void ForEachLine(std::string_view text, F&& f) {
  std::int64_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    f(text.substr(pos, end - pos), ++line_no);
    pos = end + 1;
  }
}

}  // namespace mavis::io::internal
