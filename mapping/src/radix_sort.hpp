#pragma once
// LSD radix sort of (code, index) pairs by code, stable, 11 bits per pass, passes whose digit is the
// same for every element skipped. Sorting a 120k-point scan takes 2-3 passes.
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace slict::mapping::detail {

struct CodeIndex {
  uint64_t code;
  uint32_t index;
};

/// Sorts `a` by code using `tmp` as scratch; `bits` bounds the codes (code < 2^bits).
inline void radix_sort(std::vector<CodeIndex>& a, std::vector<CodeIndex>& tmp, int bits) {
  constexpr int kDigit = 11;
  constexpr size_t kBuckets = size_t{1} << kDigit;
  const size_t n = a.size();
  tmp.resize(n);
  const int passes = (bits + kDigit - 1) / kDigit;
  std::vector<std::array<uint32_t, kBuckets>> hist(static_cast<size_t>(passes));
  for (auto& h : hist) h.fill(0);
  for (const CodeIndex& e : a) {
    for (int p = 0; p < passes; ++p) ++hist[static_cast<size_t>(p)][(e.code >> (p * kDigit)) & (kBuckets - 1)];
  }
  for (int p = 0; p < passes; ++p) {
    auto& h = hist[static_cast<size_t>(p)];
    bool trivial = false;
    for (uint32_t c : h) {
      if (c == n) trivial = true;
      if (c != 0) break;
    }
    if (trivial) continue;
    uint32_t sum = 0;
    for (uint32_t& c : h) {
      const uint32_t k = c;
      c = sum;
      sum += k;
    }
    const int shift = p * kDigit;
    for (const CodeIndex& e : a) tmp[h[(e.code >> shift) & (kBuckets - 1)]++] = e;
    a.swap(tmp);
  }
}

}  // namespace slict::mapping::detail
