// libFuzzer target: parse_pcd() and parse_ply() on arbitrary bytes (each input goes to both). A table
// that parses must be well formed (PointTable::check), convert to a PointCloud or fail cleanly, and
// survive every writer -- PCD ascii and binary, PLY ascii and binary -- and its reader unchanged (names,
// types, values bit for bit, NaN as NaN). A writer may refuse only what its format cannot hold: PLY has
// no 64-bit integers, a 64-bit integer rounded to double may fall outside its type, and PCD needs a field
// and takes "_" for padding. A broken check traps.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "slict/mapping/pcd_ply.hpp"

namespace {

using slict::mapping::PointTable;
using slict::mapping::ScalarType;

bool is_64bit_int(ScalarType t) { return t == ScalarType::kInt64 || t == ScalarType::kUInt64; }

bool has_64bit_int(const PointTable& t) {
  for (const auto& f : t.fields) {
    if (is_64bit_int(f.type)) return true;
  }
  return false;
}

/// PCD readers drop columns named "_" (padding), so the PCD writer refuses that name.
bool has_padding_name(const PointTable& t) {
  for (const auto& f : t.fields) {
    if (f.name == "_") return true;
  }
  return false;
}

bool same_value(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b;  // -0 and +0 are one value of every integer type
}

bool same_table(const PointTable& a, const PointTable& b) {
  if (a.fields.size() != b.fields.size()) return false;
  for (size_t i = 0; i < a.fields.size(); ++i) {
    const auto& fa = a.fields[i];
    const auto& fb = b.fields[i];
    if (fa.name != fb.name || fa.type != fb.type || fa.values.size() != fb.values.size()) return false;
    for (size_t k = 0; k < fa.values.size(); ++k) {
      if (!same_value(fa.values[k], fb.values[k])) return false;
    }
  }
  return true;
}

enum class Writer { kPcdAscii, kPcdBinary, kPlyAscii, kPlyBinary };

void round_trip(const PointTable& t, Writer w) {
  const bool pcd = w == Writer::kPcdAscii || w == Writer::kPcdBinary;
  const auto bytes = pcd ? slict::mapping::encode_pcd(t, w == Writer::kPcdAscii ? slict::mapping::PcdEncoding::kAscii
                                                                         : slict::mapping::PcdEncoding::kBinary)
                         : slict::mapping::encode_ply(t, w == Writer::kPlyAscii ? slict::mapping::PlyEncoding::kAscii
                                                                         : slict::mapping::PlyEncoding::kBinaryLittleEndian);
  if (!bytes.ok()) {
    const bool explained = has_64bit_int(t) || (pcd && (t.fields.empty() || has_padding_name(t)));
    if (!explained) __builtin_trap();
    return;
  }
  const auto again = pcd ? slict::mapping::parse_pcd(*bytes, "again") : slict::mapping::parse_ply(*bytes, "again");
  if (!again.ok() || !same_table(t, *again)) __builtin_trap();
}

void check(const slict::Result<PointTable>& t) {
  if (!t.ok()) return;
  if (!t->check().ok()) __builtin_trap();
  const auto cloud = slict::mapping::to_point_cloud(*t, "fuzz");
  if (cloud.ok() && cloud->size() != t->size()) __builtin_trap();
  for (Writer w : {Writer::kPcdAscii, Writer::kPcdBinary, Writer::kPlyAscii, Writer::kPlyBinary}) round_trip(*t, w);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  check(slict::mapping::parse_pcd(bytes, "fuzz.pcd"));
  check(slict::mapping::parse_ply(bytes, "fuzz.ply"));
  return 0;
}
