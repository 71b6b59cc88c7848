// PCD and PLY readers/writers: round trips over every type and encoding, the real registration pair
// stored in both formats, LZF-compressed PCD, big-endian PLY, and errors that name the problem.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "slict/mapping/pcd_ply.hpp"

namespace slict::mapping {
namespace {

PointTable sample_table() {
  PointTable t;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t.fields.push_back({"x", ScalarType::kFloat32, {1.5, -2.25, 3.1f, nan}});
  t.fields.push_back({"d", ScalarType::kFloat64, {0.1, -1e300, 123456789.123456789, 5e-324}});
  t.fields.push_back({"i8", ScalarType::kInt8, {-128, 127, 0, -1}});
  t.fields.push_back({"u8", ScalarType::kUInt8, {0, 255, 1, 2}});
  t.fields.push_back({"i16", ScalarType::kInt16, {-32768, 32767, 5, 6}});
  t.fields.push_back({"u16", ScalarType::kUInt16, {0, 65535, 7, 8}});
  t.fields.push_back({"i32", ScalarType::kInt32, {-2147483648.0, 2147483647.0, 9, 10}});
  t.fields.push_back({"u32", ScalarType::kUInt32, {0, 4294967295.0, 11, 12}});
  return t;
}

void expect_equal(const PointTable& a, const PointTable& b) {
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (size_t f = 0; f < a.fields.size(); ++f) {
    EXPECT_EQ(a.fields[f].name, b.fields[f].name);
    EXPECT_EQ(a.fields[f].type, b.fields[f].type) << a.fields[f].name;
    ASSERT_EQ(a.fields[f].values.size(), b.fields[f].values.size());
    for (size_t i = 0; i < a.fields[f].values.size(); ++i) {
      double va = a.fields[f].values[i], vb = b.fields[f].values[i];
      if (a.fields[f].type == ScalarType::kFloat32) va = static_cast<double>(static_cast<float>(va));
      if (std::isnan(va)) {
        EXPECT_TRUE(std::isnan(vb));
      } else {
        EXPECT_EQ(va, vb) << a.fields[f].name << " row " << i;
      }
    }
  }
}

TEST(PcdPly, RoundTripsEveryTypeAndEncoding) {
  const PointTable t = sample_table();
  for (const auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary}) {
    auto bytes = encode_pcd(t, enc);
    ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
    auto back = parse_pcd(*bytes, "mem.pcd");
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    expect_equal(t, *back);
  }
  for (const auto enc : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
    auto bytes = encode_ply(t, enc);
    ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
    auto back = parse_ply(*bytes, "mem.ply");
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    expect_equal(t, *back);
  }
  PointTable wide;
  wide.fields.push_back({"big", ScalarType::kInt64, {-9007199254740992.0, 42}});
  auto pcd = encode_pcd(wide, PcdEncoding::kBinary);
  ASSERT_TRUE(pcd.ok());
  expect_equal(wide, *parse_pcd(*pcd, "wide.pcd"));
  EXPECT_EQ(encode_ply(wide, PlyEncoding::kAscii).error().code, ErrorCode::kUnsupported);
}

TEST(PcdPly, WritersRejectUnrepresentableValues) {
  PointTable t;
  t.fields.push_back({"u8", ScalarType::kUInt8, {256}});
  EXPECT_NE(encode_pcd(t, PcdEncoding::kBinary).error().message.find("'u8' row 0"), std::string::npos);
  t.fields[0].values[0] = 1.5;
  EXPECT_FALSE(encode_ply(t, PlyEncoding::kAscii).ok());
  t.fields.push_back({"u8", ScalarType::kUInt8, {1}});
  EXPECT_NE(encode_pcd(t, PcdEncoding::kAscii).error().message.find("twice"), std::string::npos);
}

TEST(PcdPly, CountFieldsAndPaddingInPcd) {
  const std::string pcd =
      "VERSION .7\nFIELDS x _ h\nSIZE 4 2 1\nTYPE F U U\nCOUNT 1 1 3\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
      "1 0 1 2 3\n-1.5 9 4 5 6\n";
  auto t = parse_pcd(pcd, "count.pcd");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  ASSERT_EQ(t->fields.size(), 4u);
  EXPECT_EQ(t->fields[1].name, "h_0");
  EXPECT_EQ(t->find("h_2")->values[1], 6.0);
  EXPECT_EQ(t->find("x")->values[1], -1.5);
  EXPECT_EQ(t->find("_"), nullptr);
}

/// A binary_compressed PCD of fields x (float) and n (uint8), encoded with an LZF literal run and one
/// back reference.
TEST(PcdPly, ReadsLzfCompressedPcd) {
  const float xs[4] = {1.0f, 2.0f, -3.5f, 0.25f};
  std::string raw(reinterpret_cast<const char*>(xs), sizeof(xs));  // field-major: x x x x, then n n n n
  raw += std::string("\x07\x07\x07\x07", 4);
  // LZF: a literal run of the 16 x bytes and the first n byte, then a back reference copying 3 bytes
  // from 1 byte back (control byte: length - 2 in the top 3 bits, offset - 1 in the low 5 and the next byte).
  std::string lzf;
  lzf += static_cast<char>(16);  // 17 literal bytes
  lzf += raw.substr(0, 17);
  lzf += static_cast<char>(1 << 5);
  lzf += static_cast<char>(0);
  std::string body;
  const uint32_t packed = static_cast<uint32_t>(lzf.size()), unpacked = static_cast<uint32_t>(raw.size());
  body.append(reinterpret_cast<const char*>(&packed), 4);
  body.append(reinterpret_cast<const char*>(&unpacked), 4);
  body += lzf;
  const std::string head = "FIELDS x n\nSIZE 4 1\nTYPE F U\nCOUNT 1 1\nWIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n";
  auto t = parse_pcd(head + body, "lzf.pcd");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  EXPECT_EQ(t->find("x")->values, (std::vector<double>{1.0, 2.0, -3.5, 0.25}));
  EXPECT_EQ(t->find("n")->values, (std::vector<double>{7, 7, 7, 7}));
  std::string broken = head + body;
  broken.back() = static_cast<char>(200);  // back reference before the start of the output
  EXPECT_EQ(parse_pcd(broken, "lzf.pcd").error().code, ErrorCode::kCorrupt);
}

TEST(PcdPly, ReadsBigEndianPlyAndSkipsListsAndOtherElements) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment test\nelement camera 1\nproperty list uchar int ids\n"
      "element vertex 2\nproperty short a\nproperty list uchar float junk\nproperty double b\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  // camera: list of 2 ints
  ply += std::string("\x02\x00\x00\x00\x01\x00\x00\x00\x02", 9);
  // vertex 0: a = 258 (0x0102), junk = [], b = 1.0; vertex 1: a = -2, junk = [0.0], b = -0.5
  ply += std::string("\x01\x02\x00\x3f\xf0\x00\x00\x00\x00\x00\x00", 11);
  ply += std::string("\xff\xfe\x01\x00\x00\x00\x00\xbf\xe0\x00\x00\x00\x00\x00\x00", 15);
  auto t = parse_ply(ply, "be.ply");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  EXPECT_EQ(t->find("a")->values, (std::vector<double>{258, -2}));
  EXPECT_EQ(t->find("b")->values, (std::vector<double>{1.0, -0.5}));
  EXPECT_EQ(t->find("junk"), nullptr);
}

TEST(PcdPly, ErrorsNameTheProblem) {
  const auto expect = [](const Result<PointTable>& r, ErrorCode code, const std::string& needle) {
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_EQ(r.error().code, code) << r.error().message;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  };
  expect(parse_pcd("FIELDS x y\nSIZE 4\n", "a.pcd"), ErrorCode::kCorrupt, "header line 2: SIZE has 1 entries but FIELDS has 2");
  expect(parse_pcd("FIELDS x\nSIZE 3\nTYPE F\nWIDTH 1\nDATA binary\n", "a.pcd"), ErrorCode::kCorrupt, "TYPE F with SIZE 3");
  expect(parse_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nDATA binary\nabcd", "a.pcd"), ErrorCode::kTruncated,
         "has 4 bytes; 2 points of 4 bytes need 8");
  expect(parse_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nDATA ascii\n1\nfoo\n", "a.pcd"), ErrorCode::kCorrupt,
         "line 7: 'foo' is not a number");
  expect(parse_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nPOINTS 3\nDATA ascii\n", "a.pcd"), ErrorCode::kCorrupt, "POINTS 3");
  expect(parse_pcd("FIELDS n\nSIZE 1\nTYPE U\nWIDTH 1\nDATA ascii\n256\n", "a.pcd"), ErrorCode::kCorrupt,
         "'256' is not a uint8 value");
  expect(parse_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 3\nDATA ascii\n1\n2\n", "a.pcd"), ErrorCode::kTruncated,
         "after 2 of 3 points");
  expect(parse_pcd("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 1\nDATA lzma\n", "a.pcd"), ErrorCode::kUnsupported, "DATA 'lzma'");
  expect(parse_pcd("FIELDS x\nWIDTH 1\n", "a.pcd"), ErrorCode::kTruncated, "no DATA line");
  expect(parse_pcd("FIELDS x\nBOGUS 1\n", "a.pcd"), ErrorCode::kCorrupt, "unknown header key 'BOGUS'");
  expect(parse_ply("plx\n", "a.ply"), ErrorCode::kCorrupt, "magic");
  expect(parse_ply("ply\nformat ascii 1.0\nelement face 0\nend_header\n", "a.ply"), ErrorCode::kNotFound, "no 'vertex'");
  expect(parse_ply("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nend_header\n1234", "a.ply"),
         ErrorCode::kTruncated, "vertex 1 of 2");
  expect(parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n", "a.ply"), ErrorCode::kCorrupt,
         "unknown property type 'half'");
  expect(parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1 2\n", "a.ply"),
         ErrorCode::kCorrupt, "line 6");
  EXPECT_EQ(read_pcd("/nonexistent/x.pcd").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(read_point_table("cloud.xyz").error().code, ErrorCode::kUnsupported);
}

TEST(PcdPly, PointCloudConversionRoundTrip) {
  PointCloud c;
  for (int i = 0; i < 5; ++i) {
    Point p;
    p.x = 0.5f * float(i);
    p.y = -1.0f;
    p.z = 2.0f;
    p.intensity = float(i * i);
    p.ring = i == 2 ? Point::kNoRing : static_cast<uint16_t>(i);
    c.points.push_back(p);
  }
  const std::string path = std::string(SLICT_TEST_TMP_DIR) + "/pcd_ply_cloud.pcd";
  ASSERT_TRUE(write_pcd(path, to_point_table(c)).ok());
  auto back = read_point_cloud(path);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_EQ(back->size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(back->points[i].x, c.points[i].x);
    EXPECT_EQ(back->points[i].intensity, c.points[i].intensity);
    EXPECT_EQ(back->points[i].ring, c.points[i].ring);
  }
  PointTable no_z;
  no_z.fields.push_back({"x", ScalarType::kFloat32, {1}});
  no_z.fields.push_back({"y", ScalarType::kFloat32, {1}});
  EXPECT_EQ(to_point_cloud(no_z, "t").error().code, ErrorCode::kNotFound);
}

// Inputs seen while writing tools/fuzz/fuzz_pcd_ply.cpp; each once hung or lost data, and the target built
// before the fix reports each (a timeout or a trap). They are seeds in tools/fuzz/corpus/fuzz_pcd_ply.

/// COUNT multiplies the columns: 64 fields of COUNT 4096 once made 262 144 columns, each checked
/// against every other for a duplicate name (a hang) and holding a vector (memory out of proportion to
/// the input). A point holds at most 4096 values.
TEST(PcdPlyFuzzFindings, TooManyValuesPerPointAreRefused) {
  std::string fields = "FIELDS", size = "SIZE", type = "TYPE", count = "COUNT";
  for (int i = 0; i < 64; ++i) {
    fields += " f" + std::to_string(i);
    size += " 1";
    type += " U";
    count += " 4096";
  }
  const std::string pcd = fields + "\n" + size + "\n" + type + "\n" + count + "\nWIDTH 1\nDATA binary\n";
  const auto t = parse_pcd(pcd, "wide.pcd");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(t.error().message.find("262144 values per point"), std::string::npos) << t.error().message;
  // 4096 values in all is still read.
  const auto ok = parse_pcd("FIELDS a b\nSIZE 1 1\nTYPE U U\nCOUNT 4000 96\nWIDTH 1\nDATA binary\n" + std::string(4096, '\x05'),
                            "wide.pcd");
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_EQ(ok->fields.size(), 4096u);
  EXPECT_EQ(ok->find("b_95")->values, (std::vector<double>{5}));
}

/// Many distinct columns are checked for duplicates in n log n, and a duplicate is still named.
TEST(PcdPlyFuzzFindings, DuplicateNamesAmongManyColumns) {
  PointTable t;
  for (int i = 0; i < 20000; ++i) t.add("c" + std::to_string(i), ScalarType::kUInt8);
  EXPECT_TRUE(t.check().ok());
  t.add("c123", ScalarType::kUInt8);
  ASSERT_FALSE(t.check().ok());
  EXPECT_NE(t.check().error().message.find("'c123' appears twice"), std::string::npos);
}

/// A binary PLY element without properties holds no bytes: a count of 2^64 - 1 once looped for ever.
TEST(PcdPlyFuzzFindings, PlyElementsWithoutPropertiesHoldNothing) {
  const std::string head = "ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\n"
                           "element vertex 2\nproperty uchar x\nend_header\n";
  const auto t = parse_ply(head + "\x03\x04", "empty.ply");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  EXPECT_EQ(t->find("x")->values, (std::vector<double>{3, 4}));
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const auto v = parse_ply(std::string("ply\nformat ") + format + " 1.0\nelement vertex 18446744073709551615\nend_header\n",
                             "empty.ply");
    ASSERT_TRUE(v.ok()) << format << ": " << v.error().to_string();
    EXPECT_TRUE(v->fields.empty());
  }
}

/// fuzz_pcd_ply: an ASCII list length far beyond any integer (6.9e59) was converted to one before it was compared
/// with the values left on the line (UBSan: float-cast-overflow; under scripts/sanitize.sh this test stops there
/// without the fix). It is refused by that bound now, like a fractional, negative or not-a-number length.
TEST(PcdPlyFuzzFindings, AsciiListLengthsBeyondAnyIntegerAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                           "property list uchar int idx\nend_header\n";
  for (const char* length : {"688888888888888888888888888888888888888888888888888888888888", "1.5", "-1", "nan", "3"}) {
    const auto t = parse_ply(head + "1 " + length + " 5 6\n", "lists.ply");
    ASSERT_FALSE(t.ok()) << length;
    EXPECT_EQ(t.error().code, ErrorCode::kCorrupt) << length;
    EXPECT_NE(t.error().message.find("list length"), std::string::npos) << length << ": " << t.error().message;
  }
  const auto ok = parse_ply(head + "1 2 5 6\n", "lists.ply");
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_EQ(ok->find("x")->values, (std::vector<double>{1}));
}

/// "_" is PCD's name for padding, which readers drop: the writer refuses a column of that name instead
/// of writing a file that reads back without it.
TEST(PcdPlyFuzzFindings, PcdWriterRefusesThePaddingName) {
  PointTable t;
  t.fields.push_back({"x", ScalarType::kFloat32, {1}});
  t.fields.push_back({"_", ScalarType::kUInt8, {2}});
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary}) {
    const auto bytes = encode_pcd(t, e);
    ASSERT_FALSE(bytes.ok());
    EXPECT_EQ(bytes.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(bytes.error().message.find("'_'"), std::string::npos) << bytes.error().message;
  }
  EXPECT_TRUE(encode_ply(t, PlyEncoding::kAscii).ok());  // PLY has no such convention
}

#ifdef SLICT_HAVE_DATA
TEST(PcdPlyRealData, RegistrationScanIsTheSameInPcdAndPly) {
  const std::string dir = std::string(SLICT_DATA_DIR) + "/registration/";
  auto pcd = read_pcd(dir + "fast_gicp/251370668.pcd");
  auto ply = read_ply(dir + "small_gicp/target.ply");
  ASSERT_TRUE(pcd.ok()) << pcd.error().to_string();
  ASSERT_TRUE(ply.ok()) << ply.error().to_string();
  ASSERT_EQ(pcd->size(), 69088u);
  ASSERT_EQ(ply->size(), pcd->size());
  for (const char* axis : {"x", "y", "z"}) EXPECT_EQ(pcd->find(axis)->values, ply->find(axis)->values) << axis;
  EXPECT_EQ(pcd->find("intensity")->values, ply->find("scalar_intensity")->values);
  auto cloud = to_point_cloud(*ply, "target.ply");
  ASSERT_TRUE(cloud.ok());
  EXPECT_EQ(static_cast<double>(cloud->points[10].intensity), pcd->find("intensity")->values[10]);
}

TEST(PcdPlyRealData, BalmKeyframeHasItsEightFields) {
  auto t = read_pcd(std::string(SLICT_UNPACKED_DATA_DIR) + "/balm_head/full0.pcd");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  EXPECT_EQ(t->size(), 73452u);
  EXPECT_EQ(t->fields.size(), 8u);
  ASSERT_NE(t->find("curvature"), nullptr);
  for (double v : t->find("normal_x")->values) ASSERT_EQ(v, 0.0);  // README: normals are all 0
}
#endif

}  // namespace
}  // namespace slict::mapping
