// Source files and spans: every AST node, IR node and diagnostic points into
// text held by a SourceManager.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sg {

// A half-open byte range [begin, end) in one source file.
struct Span {
  // Index of the file in its SourceManager; kNoFile for spans that name no text.
  uint32_t file = kNoFile;
  uint32_t begin = 0;
  uint32_t end = 0;

  static constexpr uint32_t kNoFile = 0xffffffffu;
  bool valid() const { return file != kNoFile; }
};

// 1-based line and column (columns count bytes).
struct LineCol {
  uint32_t line = 0;
  uint32_t col = 0;
};

class SourceFile {
 public:
  SourceFile(std::string path, std::string text);

  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }
  LineCol Locate(uint32_t offset) const;
  // The text of a 1-based line without its newline.
  std::string_view Line(uint32_t line) const;
  uint32_t line_count() const { return static_cast<uint32_t>(line_starts_.size()); }
  // Offset of the first byte of a 1-based line and column.
  uint32_t OffsetOf(LineCol lc) const;

 private:
  std::string path_;
  std::string text_;
  std::vector<uint32_t> line_starts_;
};

// Owns every file read in one compilation (the main file and its imports).
class SourceManager {
 public:
  uint32_t Add(std::string path, std::string text);
  const SourceFile& file(uint32_t id) const { return *files_[id]; }
  uint32_t size() const { return static_cast<uint32_t>(files_.size()); }
  // Finds a file already added under this path, or returns Span::kNoFile.
  uint32_t Find(const std::string& path) const;

 private:
  std::vector<std::unique_ptr<SourceFile>> files_;
};

// Length of the well-formed UTF-8 sequence starting at s[i] (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF), or 0.
size_t Utf8SequenceLength(std::string_view s, size_t i);
// Offset of the first byte that is not well-formed UTF-8, or npos.
size_t FirstInvalidUtf8(std::string_view s);
// Appends code point `cp` (at most U+10FFFF) to `out` as UTF-8.
void AppendUtf8(std::string& out, char32_t cp);

// What DecodeSourceText found.
enum class SourceEncoding {
  Utf8,         // left as it was
  Windows1252,  // recoded: each byte outside a UTF-8 sequence read as Windows-1252
  NotText,      // left as it was: a byte no text encoding here gives (a C0 control, or 0x81, 0x8d, 0x8f, 0x90, 0x9d)
};
struct DecodedSource {
  SourceEncoding encoding = SourceEncoding::Utf8;
  // Offset of the first byte that was not UTF-8 (the same offset before and
  // after recoding: every byte before it is kept).
  size_t first_bad = 0;
  unsigned char bad_byte = 0;
};
// CityEngine files are often saved in Latin-1 or Windows-1252 (umlauts in
// comments and strings). A grammar that is not UTF-8 is recoded to UTF-8:
// well-formed UTF-8 sequences stay, every other byte is read as its
// Windows-1252 character, so no byte is misread or dropped.
DecodedSource DecodeSourceText(std::string& text);

}  // namespace sg
