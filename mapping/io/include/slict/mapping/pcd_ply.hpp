#pragma once
// PCD (v0.7; DATA ascii, binary and binary_compressed) and PLY (ascii, binary little- and big-endian)
// point files: readers and writers of a table of named columns, plus conversion to and from
// slict::PointCloud. Readers take fields by name and report what is wrong with the file and where
// (header line, byte offset, point index); they never crash on bad input.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::mapping {

enum class ScalarType : uint8_t { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64, kFloat32, kFloat64 };

/// Bytes of one value.
size_t scalar_size(ScalarType type);
/// "int8", "uint8", ..., "float64".
const char* to_string(ScalarType type);

/// One named column; values are held as double (exact for every type but 64-bit integers above 2^53).
struct PointField {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  std::vector<double> values;
};

/// Columns of equal length. A PCD field with COUNT c > 1 becomes c columns name_0 ... name_{c-1}.
struct PointTable {
  std::vector<PointField> fields;

  /// Rows (0 without fields).
  size_t size() const { return fields.empty() ? 0 : fields.front().values.size(); }
  const PointField* find(std::string_view name) const;
  /// Appends a column (values sized to size()); the name must be new.
  PointField& add(std::string name, ScalarType type);
  /// Unique non-empty names without whitespace, equal column lengths.
  Status check() const;
};

enum class PcdEncoding { kAscii, kBinary };
enum class PlyEncoding { kAscii, kBinaryLittleEndian };

/// Parses file contents; `source` names the data in error messages. A point may hold at most 4096 values
/// (all fields' COUNTs together).
Result<PointTable> parse_pcd(std::string_view bytes, const std::string& source);
/// Reads the "vertex" element's scalar properties (list properties and other elements are skipped).
Result<PointTable> parse_ply(std::string_view bytes, const std::string& source);

Result<PointTable> read_pcd(const std::string& path);
Result<PointTable> read_ply(const std::string& path);
/// By extension: .pcd or .ply (any case).
Result<PointTable> read_point_table(const std::string& path);

/// A field named "_" is refused: PCD readers drop it as padding.
Result<std::string> encode_pcd(const PointTable& table, PcdEncoding encoding);
/// PLY has no 64-bit integers: such columns are an error naming the field.
Result<std::string> encode_ply(const PointTable& table, PlyEncoding encoding);
Status write_pcd(const std::string& path, const PointTable& table, PcdEncoding encoding = PcdEncoding::kBinary);
Status write_ply(const std::string& path, const PointTable& table,
                 PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);
/// By extension (.pcd or .ply), binary.
Status write_point_table(const std::string& path, const PointTable& table);

/// x, y, z (required), intensity (from "intensity", "scalar_intensity", "reflectance" or "i", else 0),
/// ring (from "ring", else Point::kNoRing). Times are 0. `source` names the data in errors.
Result<PointCloud> to_point_cloud(const PointTable& table, const std::string& source);
/// read_point_table + to_point_cloud.
Result<PointCloud> read_point_cloud(const std::string& path);
/// x y z intensity as float32, plus ring (uint16; 65535 = none) when any point has one.
PointTable to_point_table(const PointCloud& cloud);

}  // namespace slict::mapping
