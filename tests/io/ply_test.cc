#include "mavis/io/ply.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using ::mavis::testing::TestTempDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

PointCloud RandomCloud(Rng& rng, int n, bool normals, bool colors) {
  PointCloud cloud;
  cloud.fields.push_back({"confidence", {}});
  for (int i = 0; i < n; ++i) {
    cloud.points.push_back(rng.Gaussian3(10.0));
    if (normals) cloud.normals.push_back(rng.Gaussian3().normalized());
    if (colors) {
      cloud.colors.push_back(Rgb8(static_cast<std::uint8_t>(rng.UniformInt(0, 255)),
                                  static_cast<std::uint8_t>(rng.UniformInt(0, 255)),
                                  static_cast<std::uint8_t>(rng.UniformInt(0, 255))));
    }
    cloud.fields[0].values.push_back(static_cast<float>(rng.Uniform()));
  }
  return cloud;
}

// The float rounding goes through a volatile: GCC 12.2's SLP vectorizer at -O2 drops the
// rounding of (double)(float)x when two or three of them are packed (struct {double a, b, c;}
// built from three such casts compiles to a plain copy of a and b).
double RoundToFloat(double v) {
  const volatile float f = static_cast<float>(v);
  return f;
}

Eigen::Vector3d AsFloat(const Eigen::Vector3d& v) {
  return {RoundToFloat(v.x()), RoundToFloat(v.y()), RoundToFloat(v.z())};
}

void ExpectCloudEqualsFloatCast(const PointCloud& read, const PointCloud& written) {
  ASSERT_EQ(read.size(), written.size());
  ASSERT_EQ(read.normals.size(), written.normals.size());
  ASSERT_EQ(read.colors.size(), written.colors.size());
  ASSERT_EQ(read.fields.size(), written.fields.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_EQ(read.points[i], AsFloat(written.points[i])) << i;
    if (!read.normals.empty()) {
      ASSERT_EQ(read.normals[i], AsFloat(written.normals[i])) << i;
    }
    if (!read.colors.empty()) {
      ASSERT_EQ(read.colors[i], written.colors[i]) << i;
    }
    for (std::size_t f = 0; f < read.fields.size(); ++f) {
      ASSERT_EQ(read.fields[f].values[i], written.fields[f].values[i]) << i;
    }
  }
}

TEST(Ply, BinaryPointCloudRoundTripIsBitExact) {
  Rng rng(/*seed=*/4);
  const PointCloud cloud = RandomCloud(rng, 500, /*normals=*/true, /*colors=*/true);
  for (const PlyFormat format : {PlyFormat::kBinaryLittleEndian, PlyFormat::kBinaryBigEndian}) {
    const auto first = TestTempDir() / "first.ply";
    const auto second = TestTempDir() / "second.ply";
    WritePly(first, cloud, {.format = format});
    const PointCloud read = ReadPlyPointCloud(first);
    ExpectCloudEqualsFloatCast(read, cloud);
    ASSERT_NE(read.field("confidence"), nullptr);
    WritePly(second, read, {.format = format});
    EXPECT_EQ(ReadBytes(first), ReadBytes(second));
  }
}

TEST(Ply, DoublePrecisionKeepsEveryBit) {
  Rng rng(/*seed=*/6);
  const PointCloud cloud = RandomCloud(rng, 100, /*normals=*/true, /*colors=*/false);
  const auto path = TestTempDir() / "double.ply";
  WritePly(path, cloud, {.double_precision = true});
  const PointCloud read = ReadPlyPointCloud(path);
  ASSERT_EQ(read.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(read.points[i], cloud.points[i]);
    EXPECT_EQ(read.normals[i], cloud.normals[i]);
  }
  const auto ascii = TestTempDir() / "double_ascii.ply";
  WritePly(ascii, cloud, {.format = PlyFormat::kAscii, .double_precision = true});
  const PointCloud read_ascii = ReadPlyPointCloud(ascii);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_LE((read_ascii.points[i] - cloud.points[i]).norm(), 1e-9);
  }
}

TEST(Ply, AsciiPointCloudRoundTrip) {
  Rng rng(/*seed=*/9);
  const PointCloud cloud = RandomCloud(rng, 200, /*normals=*/false, /*colors=*/true);
  const auto path = TestTempDir() / "ascii.ply";
  WritePly(path, cloud, {.format = PlyFormat::kAscii, .comments = {"test cloud"}});
  EXPECT_THAT(ReadBytes(path),
              HasSubstr("format ascii 1.0\ncomment written by mavis\ncomment test cloud\n"));
  ExpectCloudEqualsFloatCast(ReadPlyPointCloud(path), cloud);
}

TEST(Ply, MeshRoundTripInEachFormat) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.colors = {Rgb8(255, 0, 0), Rgb8(0, 255, 0), Rgb8(0, 0, 255), Rgb8(1, 2, 3)};
  for (const PlyFormat format :
       {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian, PlyFormat::kBinaryBigEndian}) {
    const auto path = TestTempDir() / "mesh.ply";
    WritePly(path, mesh, {.format = format});
    const TriangleMesh read = ReadPlyMesh(path);
    EXPECT_EQ(read.vertices, mesh.vertices);
    EXPECT_EQ(read.triangles, mesh.triangles);
    EXPECT_EQ(read.colors, mesh.colors);
    EXPECT_TRUE(read.normals.empty());
    EXPECT_EQ(ReadPlyPointCloud(path).size(), 4u);  // a mesh is also a cloud of its vertices
  }
}

TEST(Ply, ReadsOtherWritersFiles) {
  // Quads become fans; unknown elements, vertex lists and face properties are skipped; extra
  // vertex scalars of any type become float fields; int8/uint32 aliases are understood.
  const auto path = WriteTestFile("other.ply",
                                  "ply\r\n"
                                  "format ascii 1.0\r\n"
                                  "comment made by hand\r\n"
                                  "obj_info nothing\r\n"
                                  "element vertex 4\r\n"
                                  "property double x\r\nproperty double y\r\nproperty double z\r\n"
                                  "property uint16 quality\r\n"
                                  "property list uchar float uv\r\n"
                                  "element face 1\r\n"
                                  "property int8 flags\r\n"
                                  "property list uint8 uint32 vertex_index\r\n"
                                  "element edge 1\r\n"
                                  "property int vertex1\r\nproperty int vertex2\r\n"
                                  "end_header\r\n"
                                  "0 0 0 7 2 0.5 0.5\r\n"
                                  "1 0 0 8 0\r\n"
                                  "1 1 0 9 1 0.25\r\n"
                                  "+0 1e0 -0 10 0\r\n"
                                  "-1 4 0 1 2 3\r\n"
                                  "0 1\r\n");
  const TriangleMesh mesh = ReadPlyMesh(path);
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(mesh.triangles, (std::vector<Eigen::Vector3i>{{0, 1, 2}, {0, 2, 3}}));
  const PointCloud cloud = ReadPlyPointCloud(path);
  ASSERT_NE(cloud.field("quality"), nullptr);
  EXPECT_EQ(cloud.field("quality")->values, (std::vector<float>{7, 8, 9, 10}));
}

TEST(Ply, ReadsEmptyElements) {
  const std::string header =
      "ply\nformat {} 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
      "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
      "element marker 0\nend_header\n";
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const TriangleMesh mesh =
        ReadPlyMesh(WriteTestFile("empty.ply", fmt::format(fmt::runtime(header), format)));
    EXPECT_TRUE(mesh.vertices.empty());
    EXPECT_TRUE(mesh.triangles.empty());
  }
}

// A hand-made big-endian file, so the byte order is checked independently of the writer.
TEST(Ply, ReadsBigEndianBytes) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property int id\nend_header\n";
  bytes += std::string("\x3f\xc0\x00\x00", 4);  // 1.5
  bytes += std::string("\xc0\x00\x00\x00", 4);  // -2
  bytes += std::string("\x00\x00\x00\x00", 4);  // 0
  bytes += std::string("\x01\x02\x03", 3);
  bytes += std::string("\x00\x01\x00\x02", 4);  // 65538
  const PointCloud cloud = ReadPlyPointCloud(WriteTestFile("be.ply", bytes));
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(1.5, -2, 0));
  EXPECT_EQ(cloud.colors[0], Rgb8(1, 2, 3));
  EXPECT_EQ(cloud.field("id")->values[0], 65538.0f);
}

constexpr char kAsciiHeader[] =
    "ply\n"                                     // 1
    "format ascii 1.0\n"                        // 2
    "element vertex 3\n"                        // 3
    "property float x\n"                        // 4
    "property float y\n"                        // 5
    "property float z\n"                        // 6
    "element face 1\n"                          // 7
    "property list uchar int vertex_indices\n"  // 8
    "end_header\n";                             // 9

TEST(Ply, HeaderErrorsNameTheLine) {
  const auto magic = WriteTestFile("magic.ply", "plx\nformat ascii 1.0\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(magic); },
              ThrowsMessage<InputError>(HasSubstr("magic.ply:1: not a PLY file")));
  const auto format = WriteTestFile("format.ply", "ply\nformat binary 1.0\nend_header\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(format); },
              ThrowsMessage<InputError>(HasSubstr("format.ply:2: unknown PLY format 'binary'")));
  const auto type =
      WriteTestFile("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(type); },
              ThrowsMessage<InputError>(HasSubstr("type.ply:4: unknown property type 'float16'")));
  const auto orphan = WriteTestFile("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(orphan); },
              ThrowsMessage<InputError>(HasSubstr("orphan.ply:3: property before any element")));
  const auto end =
      WriteTestFile("end.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(end); },
              ThrowsMessage<InputError>(HasSubstr("end.ply:4: the header has no end_header")));
  const auto count = WriteTestFile("count.ply", "ply\nformat ascii 1.0\nelement vertex -3\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(count); },
              ThrowsMessage<InputError>(HasSubstr("count.ply:3: element count '-3'")));
  const auto noz = WriteTestFile("noz.ply",
                                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                 "x\nproperty float y\nend_header\n1 2\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(noz); },
              ThrowsMessage<InputError>(HasSubstr("noz.ply:3: vertex element has no scalar 'z'")));
  const auto color =
      WriteTestFile("color.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                    "y\nproperty float z\nproperty float red\nproperty float green\nproperty float "
                    "blue\nend_header\n1 2 3 0.5 0.5 0.5\n");
  EXPECT_THAT([&] { ReadPlyPointCloud(color); },
              ThrowsMessage<InputError>(
                  HasSubstr("color.ply:7: vertex property 'red' is float; colours must be uchar")));
  const std::string binary_header =
      "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  const std::string huge_header = fmt::format(fmt::runtime(binary_header), 2000000000);
  const auto huge = WriteTestFile("huge.ply", huge_header + "123456789012");
  EXPECT_THAT([&] { ReadPlyPointCloud(huge); },
              ThrowsMessage<InputError>(HasSubstr(fmt::format(
                  "huge.ply: byte {}, vertex 1: the file ends", huge_header.size() + 12))));
  const auto too_many =
      WriteTestFile("many.ply", fmt::format(fmt::runtime(binary_header), 4000000000));
  EXPECT_THAT([&] { ReadPlyPointCloud(too_many); },
              ThrowsMessage<InputError>(HasSubstr("many.ply:3: 4000000000 vertices are too many")));
  EXPECT_THROW(
      ReadPlyMesh(WriteTestFile("cloud.ply",
                                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                "x\nproperty float y\nproperty float z\nend_header\n1 2 3\n")),
      InputError);
}

TEST(Ply, AsciiDataErrorsNameTheLine) {
  const std::string header = kAsciiHeader;
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("short.ply", header + "0 0 0\n1 0 0\n")); },
              ThrowsMessage<InputError>(HasSubstr("short.ply:12: vertex 2: the file ends")));
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("few.ply", header + "0 0 0\n1 0\n")); },
              ThrowsMessage<InputError>(HasSubstr("few.ply:11: vertex 1: fewer values")));
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("many.ply", header + "0 0 0\n1 0 0 0\n")); },
              ThrowsMessage<InputError>(HasSubstr("many.ply:11: vertex 1: more values")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("nan.ply", header + "0 0 0\n1 nan 0\n1 1 0\n3 0 1 2\n")); },
      ThrowsMessage<InputError>(HasSubstr("nan.ply:11: vertex 1: 'nan' is not a finite float")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("inf.ply", header + "0 0 0\n1 1e39 0\n1 1 0\n3 0 1 2\n")); },
      ThrowsMessage<InputError>(HasSubstr("inf.ply:11")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("index.ply", header + "0 0 0\n1 0 0\n1 1 0\n3 0 1 3\n")); },
      ThrowsMessage<InputError>(HasSubstr("index.ply:13: face 0: vertex index 3 out of range")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("neg.ply", header + "0 0 0\n1 0 0\n1 1 0\n3 0 -1 2\n")); },
      ThrowsMessage<InputError>(HasSubstr("neg.ply:13: face 0: vertex index -1 out of range")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("two.ply", header + "0 0 0\n1 0 0\n1 1 0\n2 0 1\n")); },
      ThrowsMessage<InputError>(HasSubstr("two.ply:13: face 0: a face needs at least 3 vertices")));
  EXPECT_THAT(
      [&] { ReadPlyMesh(WriteTestFile("count.ply", header + "0 0 0\n1 0 0\n1 1 0\n300 0 1 2\n")); },
      ThrowsMessage<InputError>(HasSubstr("count.ply:13: face 0: '300' is not a uchar")));
  EXPECT_THAT(
      [&] {
        ReadPlyMesh(WriteTestFile("tail.ply", header + "0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n\n7\n"));
      },
      ThrowsMessage<InputError>(HasSubstr("tail.ply:15: data after the last element")));
}

TEST(Ply, BinaryDataErrorsNameTheByteAndElement) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  const auto path = TestTempDir() / "good.ply";
  WritePly(path, mesh);
  const std::string good = ReadBytes(path);
  const std::size_t data = good.find("end_header\n") + 11;
  ASSERT_EQ(good.size(), data + 3 * 12 + 13);

  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("cut.ply", good.substr(0, data + 3 * 12 + 5))); },
              ThrowsMessage<InputError>(HasSubstr(
                  fmt::format("cut.ply: byte {}, face 0: the file ends", data + 3 * 12 + 5))));
  std::string nan = good;
  const float nan_value = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + data + 12 + 4, &nan_value, 4);  // vertex 1, y
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("nan.ply", nan)); },
              ThrowsMessage<InputError>(HasSubstr(
                  fmt::format("nan.ply: byte {}, vertex 1: float nan is not finite", data + 16))));
  std::string index = good;
  const std::int32_t bad_index = 3;
  std::memcpy(index.data() + data + 36 + 1 + 8, &bad_index, 4);  // face 0, third index
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("index.ply", index)); },
              ThrowsMessage<InputError>(HasSubstr("index.ply: byte")));
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("index.ply", index)); },
              ThrowsMessage<InputError>(
                  HasSubstr("face 0: vertex index 3 out of range (the file has 3 vertices)")));
  EXPECT_THAT([&] { ReadPlyMesh(WriteTestFile("long.ply", good + "xy")); },
              ThrowsMessage<InputError>(HasSubstr(
                  fmt::format("long.ply: byte {}: 2 bytes after the last element", good.size()))));
}

}  // namespace
}  // namespace mavis::io
