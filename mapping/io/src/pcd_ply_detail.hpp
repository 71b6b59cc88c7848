#pragma once
// Shared pieces of the PCD and PLY readers and writers (internal to slict_mapping_io).
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::mapping::point_file {

Result<std::string> read_file(const std::string& path);
Status write_file(const std::string& path, const std::string& bytes);

/// Splits on spaces and tabs (a trailing '\r' is dropped).
std::vector<std::string_view> split_words(std::string_view line);
/// Parses a whole word as an unsigned count / a number; false on anything else.
bool parse_count(std::string_view word, uint64_t& out);
bool parse_number(std::string_view word, double& out);

/// Reads one value of `type` at p (little- or big-endian) as double.
double load_scalar(const unsigned char* p, ScalarType type, bool big_endian);
/// Whether `v` can be stored as `type` (integer types: an integer in range; floats: anything).
bool representable(double v, ScalarType type);
/// Writes `v` as `type` (little-endian) to out; false when v is not representable (NaN or out of range for
/// an integer type, or not an integer).
bool store_scalar(double v, ScalarType type, std::string& out);
/// The value as text: integers exactly, float32 and float64 with the shortest round-trip digits.
void append_text(double v, ScalarType type, std::string& out);

/// 'text', built by appending (GCC 12 at -O3 warns falsely, -Wrestrict, on "'" + std::string(...)).
std::string quote(std::string_view text);

/// "name: row i: value v is not representable as <type>"
Error unrepresentable(const PointField& f, size_t row);

}  // namespace slict::mapping::point_file
