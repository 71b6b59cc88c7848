#pragma once
// LSD radix sort of (code, index) pairs by code, stable; passes whose digit is the same for every
// element are skipped. Sorting a 120k-point scan takes 2-3 passes.
#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace slict::mapping::detail {

struct CodeIndex {
  uint64_t code;
  uint32_t index;
};

/// Sorts `a` by code using `tmp` as scratch; `bits` bounds the codes (code < 2^bits). Digits of at most
/// 12 bits (a 16 KiB histogram per pass, in L1), as few passes as that allows.
inline void radix_sort(std::vector<CodeIndex>& a, std::vector<CodeIndex>& tmp, int bits) {
  constexpr int kMaxDigit = 12;
  const int passes = std::max(1, (bits + kMaxDigit - 1) / kMaxDigit);
  const int digit = (bits + passes - 1) / passes;
  const size_t buckets = size_t{1} << digit;
  const uint64_t mask = buckets - 1;
  const size_t n = a.size();
  tmp.resize(n);
  std::vector<uint32_t> hist(static_cast<size_t>(passes) * buckets, 0);
  for (const CodeIndex& e : a) {
    for (int p = 0; p < passes; ++p) ++hist[static_cast<size_t>(p) * buckets + ((e.code >> (p * digit)) & mask)];
  }
  for (int p = 0; p < passes; ++p) {
    uint32_t* h = hist.data() + static_cast<size_t>(p) * buckets;
    bool trivial = false;
    for (size_t b = 0; b < buckets; ++b) {
      if (h[b] == n) trivial = true;
      if (h[b] != 0) break;
    }
    if (trivial) continue;
    uint32_t sum = 0;
    for (size_t b = 0; b < buckets; ++b) {
      const uint32_t k = h[b];
      h[b] = sum;
      sum += k;
    }
    const int shift = p * digit;
    for (const CodeIndex& e : a) tmp[h[(e.code >> shift) & mask]++] = e;
    a.swap(tmp);
  }
}

}  // namespace slict::mapping::detail
