// Numbers as text, fast: the OBJ writer's inner loop. Each function writes at
// p and returns the end of what it wrote. The common cases are inline; the
// rest goes to fmt.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace sg::text {

// Enough room for any number below (a float's longest shortest form is 15
// characters, a uint32 10).
constexpr size_t kMaxNumberChars = 24;

namespace detail {

// "00" .. "99".
struct DigitPairs {
  char text[200];
  constexpr DigitPairs() : text() {
    for (int i = 0; i < 100; ++i) {
      text[2 * i] = static_cast<char>('0' + i / 10);
      text[2 * i + 1] = static_cast<char>('0' + i % 10);
    }
  }
};
inline constexpr DigitPairs kPairs;

inline int DigitCount(uint32_t v) {
  if (v < 100000) return v < 100 ? (v < 10 ? 1 : 2) : v < 1000 ? 3 : v < 10000 ? 4 : 5;
  return v < 10000000 ? (v < 1000000 ? 6 : 7) : v < 100000000 ? 8 : v < 1000000000 ? 9 : 10;
}

// Writes v with exactly `digits` digits (leading zeros), right to left.
inline void WriteDigits(char* p, uint32_t v, int digits) {
  char* q = p + digits;
  while (digits >= 2) {
    q -= 2;
    std::memcpy(q, kPairs.text + 2 * (v % 100), 2);
    v /= 100;
    digits -= 2;
  }
  if (digits == 1) *--q = static_cast<char>('0' + v % 10);
}

// fmt's "{}" for what the inline paths do not take.
char* AppendFloatGeneral(char* p, float x);

}  // namespace detail

inline char* AppendU32(char* p, uint32_t v) {
  const int n = detail::DigitCount(v);
  detail::WriteDigits(p, v, n);
  return p + n;
}

// The shortest decimal that reads back as the same float, character for
// character what fmt's "{}" writes (tests/unit/export_test.cpp compares the
// two). Zero, whole numbers, and numbers with up to three decimals below 4096,
// which is most of what grammars make, skip the general algorithm.
inline char* AppendFloat(char* p, float x) {
  const float a = std::fabs(x);
  if (a == 0) {
    // fmt writes -0 as "-0".
    if (std::signbit(x)) *p++ = '-';
    *p++ = '0';
    return p;
  }
  if (a < 4096.0f && a >= 0.001f) {
    // The nearest thousandth k / 1000, if it reads back as x, gives the
    // shortest form once its trailing zeros go: below 4096 floats are closer
    // together than 0.001, so only the nearest decimal with at most three
    // places can read back, and fewer places are fewer significant digits.
    // It reads back when it lies within half a float step of x (a quarter
    // below a power of two, where the step below is half as wide); a * 1000
    // and a * 1000 - k are exact in a double, and no such decimal below 4096
    // lies exactly half a step away.
    const double scaled = static_cast<double>(a) * 1000.0;
    const auto k = static_cast<uint32_t>(scaled + 0.5);
    const double off = scaled - static_cast<double>(k);
    uint32_t bits;
    std::memcpy(&bits, &a, sizeof bits);
    const uint64_t step_bits = static_cast<uint64_t>((bits >> 23) - 127 - 23 + 1023) << 52;
    double step;
    std::memcpy(&step, &step_bits, sizeof step);
    const double limit = (off > 0 && (bits & 0x7fffff) == 0 ? 250.0 : 500.0) * step;
    if (std::fabs(off) < limit) {
      if (x < 0) *p++ = '-';
      p = AppendU32(p, k / 1000);
      uint32_t frac = k % 1000;
      if (frac != 0) {
        int d = 3;
        while (frac % 10 == 0) {
          frac /= 10;
          --d;
        }
        *p++ = '.';
        detail::WriteDigits(p, frac, d);
        p += d;
      }
      return p;
    }
  } else if (a >= 4096.0f && a < 16777216.0f && a == std::floor(a)) {
    if (x < 0) *p++ = '-';
    return AppendU32(p, static_cast<uint32_t>(a));
  }
  return detail::AppendFloatGeneral(p, x);
}

}  // namespace sg::text
