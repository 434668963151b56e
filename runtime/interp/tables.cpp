#include "runtime/interp/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

#include "compiler/base/source.h"
#include "compiler/check/check.h"

namespace sg {

namespace {

constexpr size_t kMaxTableBytes = size_t{64} << 20;

// UTF-16 (after its byte-order mark) as UTF-8; a lone surrogate is '?'.
std::string FromUtf16(const std::string& b, bool little) {
  std::string out;
  auto unit = [&](size_t i) {
    const auto lo = static_cast<uint8_t>(b[i + (little ? 0 : 1)]), hi = static_cast<uint8_t>(b[i + (little ? 1 : 0)]);
    return static_cast<uint32_t>(hi) << 8 | lo;
  };
  for (size_t i = 2; i + 1 < b.size(); i += 2) {
    uint32_t c = unit(i);
    if (c >= 0xd800 && c < 0xdc00 && i + 3 < b.size() && unit(i + 2) >= 0xdc00 && unit(i + 2) < 0xe000) {
      c = 0x10000 + ((c - 0xd800) << 10) + (unit(i + 2) - 0xdc00);
      i += 2;
    } else if (c >= 0xd800 && c < 0xe000) {
      c = '?';
    }
    AppendUtf8(out, c);
  }
  return out;
}

// The cells of one line split at `delim` (' ': runs of blanks), quotes kept
// together, each cell trimmed of blanks.
std::vector<std::string> Cells(const std::string& line, char delim) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false, any = false;
  auto flush = [&] {
    const size_t a = cell.find_first_not_of(" \t"), b = cell.find_last_not_of(" \t");
    cells.push_back(a == std::string::npos ? std::string() : cell.substr(a, b - a + 1));
    cell.clear();
    any = false;
  };
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cell += ch;
      }
    } else if (ch == '"' && cell.find_first_not_of(" \t") == std::string::npos) {
      quoted = true;
      any = true;
    } else if (delim == ' ' ? (ch == ' ' || ch == '\t') : ch == delim) {
      if (delim == ' ' && !any && cell.empty()) continue;  // runs of blanks are one
      flush();
    } else {
      cell += ch;
      any = true;
    }
  }
  if (any || !cell.empty() || delim != ' ') flush();
  return cells;
}

bool ParseNumber(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

bool ParseTable(const std::string& bytes, bool numbers, ir::Array& out, std::string& error) {
  std::string text;
  if (bytes.size() >= 2 && static_cast<uint8_t>(bytes[0]) == 0xff && static_cast<uint8_t>(bytes[1]) == 0xfe) {
    text = FromUtf16(bytes, true);
  } else if (bytes.size() >= 2 && static_cast<uint8_t>(bytes[0]) == 0xfe && static_cast<uint8_t>(bytes[1]) == 0xff) {
    text = FromUtf16(bytes, false);
  } else {
    text = bytes.size() >= 3 && bytes.compare(0, 3, "\xef\xbb\xbf") == 0 ? bytes.substr(3) : bytes;
    if (text.find('\0') != std::string::npos) {
      error = "it is not text (a NUL byte, and no UTF-16 byte-order mark)";
      return false;
    }
  }
  std::vector<std::string> lines;
  for (size_t at = 0; at <= text.size();) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (char& ch : line) {
      if (static_cast<uint8_t>(ch) < 0x20 && ch != '\t') ch = '?';
    }
    lines.push_back(std::move(line));
    at = end + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  char delim = ' ';
  if (!lines.empty()) {
    size_t best = 0;
    for (char d : {',', ';', '\t'}) {
      const auto n = static_cast<size_t>(std::count(lines[0].begin(), lines[0].end(), d));
      if (n > best) {
        best = n;
        delim = d;
      }
    }
  }
  std::vector<std::vector<std::string>> rows;
  size_t columns = 0;
  for (const std::string& line : lines) {
    rows.push_back(Cells(line, delim));
    columns = std::max(columns, rows.back().size());
  }
  if (rows.size() * columns > (size_t{1} << 26)) {
    error = fmt::format("{} x {} cells are too many", rows.size(), columns);
    return false;
  }
  out = ir::Array{};
  if (columns == 0) return true;  // no cells: the empty array
  out.rows = static_cast<uint32_t>(rows.size());
  out.columns = static_cast<uint32_t>(columns);
  out.items.reserve(rows.size() * columns);
  for (const auto& row : rows) {
    for (size_t c = 0; c < columns; ++c) {
      const std::string cell = c < row.size() ? row[c] : std::string();
      double v = 0;
      if (!numbers) {
        out.items.push_back(ir::Value::String(cell));
      } else {
        out.items.push_back(ir::Value::Float(ParseNumber(cell, v) ? v : std::numeric_limits<double>::quiet_NaN()));
      }
    }
  }
  return true;
}

std::shared_ptr<const ir::Array> ReadTable(const std::string& path, bool numbers, std::string& error) {
  static std::mutex mutex;
  // Keyed by the file's time and size too: a long-lived process (the
  // language server) sees an edited table.
  static std::map<std::string, std::shared_ptr<const ir::Array>> cache;
  std::error_code ec;
  const auto stamp = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  const auto bytes_on_disk = std::filesystem::file_size(path, ec);
  const std::string key = fmt::format("{}|{}|{}|{}", numbers, stamp, ec ? 0 : bytes_on_disk, path);
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  std::string bytes;
  if (!ReadFile(path, bytes, error, kMaxTableBytes, "")) return nullptr;
  auto table = std::make_shared<ir::Array>();
  if (!ParseTable(bytes, numbers, *table, error)) return nullptr;
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(table)).first->second;
}

}  // namespace sg
