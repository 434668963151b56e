#include "compiler/base/source.h"

#include <algorithm>

namespace sg {

SourceFile::SourceFile(std::string path, std::string text)
    : path_(std::move(path)), text_(std::move(text)) {
  line_starts_.push_back(0);
  for (uint32_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') {
      line_starts_.push_back(i + 1);
    }
  }
}

LineCol SourceFile::Locate(uint32_t offset) const {
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  uint32_t line = static_cast<uint32_t>(it - line_starts_.begin());
  return {line, offset - line_starts_[line - 1] + 1};
}

std::string_view SourceFile::Line(uint32_t line) const {
  if (line == 0 || line > line_starts_.size()) {
    return {};
  }
  uint32_t begin = line_starts_[line - 1];
  uint32_t end = line < line_starts_.size() ? line_starts_[line] : static_cast<uint32_t>(text_.size());
  while (end > begin && (text_[end - 1] == '\n' || text_[end - 1] == '\r')) {
    --end;
  }
  return std::string_view(text_).substr(begin, end - begin);
}

uint32_t SourceFile::OffsetOf(LineCol lc) const {
  if (lc.line == 0 || lc.line > line_starts_.size()) {
    return static_cast<uint32_t>(text_.size());
  }
  uint32_t off = line_starts_[lc.line - 1] + (lc.col > 0 ? lc.col - 1 : 0);
  return std::min<uint32_t>(off, static_cast<uint32_t>(text_.size()));
}

uint32_t SourceManager::Add(std::string path, std::string text) {
  files_.push_back(std::make_unique<SourceFile>(std::move(path), std::move(text)));
  return static_cast<uint32_t>(files_.size() - 1);
}

uint32_t SourceManager::Find(const std::string& path) const {
  for (uint32_t i = 0; i < files_.size(); ++i) {
    if (files_[i]->path() == path) {
      return i;
    }
  }
  return Span::kNoFile;
}

size_t Utf8SequenceLength(std::string_view s, size_t i) {
  auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  unsigned char c = byte(i);
  if (c < 0x80) return 1;
  size_t extra = 0;
  unsigned char lo = 0x80, hi = 0xbf;
  if (c >= 0xc2 && c <= 0xdf) {
    extra = 1;
  } else if (c >= 0xe0 && c <= 0xef) {
    extra = 2;
    if (c == 0xe0) lo = 0xa0;
    if (c == 0xed) hi = 0x9f;
  } else if (c >= 0xf0 && c <= 0xf4) {
    extra = 3;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (i + extra >= s.size()) return 0;
  for (size_t k = 1; k <= extra; ++k) {
    unsigned char b = byte(i + k);
    unsigned char min = k == 1 ? lo : 0x80, max = k == 1 ? hi : 0xbf;
    if (b < min || b > max) return 0;
  }
  return extra + 1;
}

size_t FirstInvalidUtf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    size_t n = Utf8SequenceLength(s, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string::npos;
}

namespace {

// Windows-1252's 0x80..0x9f (0 where the code page leaves a byte undefined);
// 0xa0..0xff are Latin-1, the same code points.
constexpr char16_t kWindows1252High[32] = {
    0x20ac, 0,      0x201a, 0x0192, 0x201e, 0x2026, 0x2020, 0x2021, 0x02c6, 0x2030, 0x0160,
    0x2039, 0x0152, 0,      0x017d, 0,      0,      0x2018, 0x2019, 0x201c, 0x201d, 0x2022,
    0x2013, 0x2014, 0x02dc, 0x2122, 0x0161, 0x203a, 0x0153, 0,      0x017e, 0x0178};

}  // namespace

void AppendUtf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
}

DecodedSource DecodeSourceText(std::string& text) {
  DecodedSource d;
  size_t bad = FirstInvalidUtf8(text);
  if (bad == std::string::npos) return d;
  d.first_bad = bad;
  d.bad_byte = static_cast<unsigned char>(text[bad]);
  std::string out = text.substr(0, bad);
  out.reserve(text.size() + text.size() / 8);
  for (size_t i = bad; i < text.size();) {
    size_t n = Utf8SequenceLength(text, i);
    if (n > 1) {
      out.append(text, i, n);
      i += n;
      continue;
    }
    auto c = static_cast<unsigned char>(text[i]);
    bool control = c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f';
    char32_t cp = c < 0x80 ? c : c < 0xa0 ? kWindows1252High[c - 0x80] : c;
    if (control || cp == 0) {
      d.encoding = SourceEncoding::NotText;
      return d;
    }
    AppendUtf8(out, cp);
    ++i;
  }
  d.encoding = SourceEncoding::Windows1252;
  text = std::move(out);
  return d;
}

}  // namespace sg
