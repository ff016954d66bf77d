// The sensor decoders (src/sensors) against expectations computed here by other means: a PCD writer and
// an LZF compressor of this file's own, and the pinhole projection written out per axis.
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "roadmap/sensors/depth_image.h"
#include "roadmap/sensors/lzf.h"
#include "roadmap/sensors/pcd.h"
#include "roadmap/sensors/sensor_error.h"

namespace roadmap::sensors {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Greedy LZF from the format's definition: literal runs of up to 32, back references of 3 to 264 bytes
// within 8192, found by a plain scan (slow and simple: the opposite of liblzf's hash table).
std::string lzfCompress(const std::string& in) {
  std::string out, lit;
  auto flush = [&] {
    for (size_t at = 0; at < lit.size(); at += 32) {
      const size_t n = std::min<size_t>(32, lit.size() - at);
      out.push_back(static_cast<char>(n - 1));
      out.append(lit, at, n);
    }
    lit.clear();
  };
  size_t i = 0;
  while (i < in.size()) {
    size_t best = 0, best_off = 0;
    for (size_t off = 1; off <= std::min<size_t>(i, 8192); ++off) {
      size_t n = 0;
      while (n < 264 && i + n < in.size() && in[i + n] == in[i - off + n]) ++n;
      if (n > best) best = n, best_off = off;
    }
    if (best < 3) {
      lit.push_back(in[i++]);
      continue;
    }
    flush();
    const size_t len = best - 2, off = best_off - 1;
    if (len < 7) {
      out.push_back(static_cast<char>(len << 5 | off >> 8));
    } else {
      out.push_back(static_cast<char>(7 << 5 | off >> 8));
      out.push_back(static_cast<char>(len - 7));
    }
    out.push_back(static_cast<char>(off & 0xff));
    i += best;
  }
  flush();
  return out;
}

bool decompress(const std::string& in, std::string* out, size_t size) {
  out->assign(size, '\0');
  return lzfDecompress(reinterpret_cast<const uint8_t*>(in.data()), in.size(), reinterpret_cast<uint8_t*>(&(*out)[0]),
                       size);
}

TEST(Lzf, RoundTripsDataCompressedByAnIndependentCompressor) {
  std::mt19937 rng(3);
  std::string mixed;
  for (int k = 0; k < 3000; ++k) mixed.push_back(static_cast<char>(rng() % 7 == 0 ? rng() : 'a' + k % 5));
  for (const std::string& in : {std::string("abc"), std::string(1000, 'z'), mixed}) {
    const std::string packed = lzfCompress(in);
    std::string out;
    ASSERT_TRUE(decompress(packed, &out, in.size()));
    EXPECT_EQ(out, in);
  }
}

TEST(Lzf, RefusesBackReferencesBeforeTheStartTruncationAndTheWrongSize) {
  std::string out;
  EXPECT_FALSE(decompress(std::string("\x20\x00", 2), &out, 3));  // a copy with nothing before it
  EXPECT_FALSE(decompress(std::string("\x04"
                                      "ab",
                                      3),
                          &out, 5));  // a literal run past the input
  EXPECT_FALSE(decompress(std::string("\x00"
                                      "a"
                                      "\xe0",
                                      3),
                          &out, 20));  // a long copy without its length
  EXPECT_FALSE(decompress(std::string("\x00"
                                      "a"
                                      "\x20",
                                      3),
                          &out, 4));  // a copy without its offset
  const std::string packed = lzfCompress(std::string(100, 'q'));
  EXPECT_FALSE(decompress(packed, &out, 99));
  EXPECT_FALSE(decompress(packed, &out, 101));
  EXPECT_TRUE(decompress(packed, &out, 100));
}

// A PCD file written field by field: x y z (F 4 or 8), rgb (U 4), normal (F 8, COUNT 3), label (I 2).
struct TestPoint {
  double x, y, z;
};

std::string floatBytes(double v, int size) {
  std::string b(size, '\0');
  if (size == 4) {
    float f = static_cast<float>(v);
    std::memcpy(&b[0], &f, 4);
  } else {
    std::memcpy(&b[0], &v, 8);
  }
  return b;
}

std::string pcd(const std::vector<TestPoint>& pts, const std::string& kind, int xyz_size = 4,
                const std::string& points_line = "") {
  const char t = 'F';
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y rgb z normal label\n";
  h +=
      "SIZE " + std::to_string(xyz_size) + " " + std::to_string(xyz_size) + " 4 " + std::to_string(xyz_size) + " 8 2\n";
  h += std::string("TYPE ") + t + " " + t + " U " + t + " F I\nCOUNT 1 1 1 1 3 1\n";
  h += "WIDTH " + std::to_string(pts.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n";
  h += points_line.empty() ? "POINTS " + std::to_string(pts.size()) + "\n" : points_line;
  h += "DATA " + kind + "\n";
  std::vector<std::string> fields[6];
  for (size_t i = 0; i < pts.size(); ++i) {
    fields[0].push_back(floatBytes(pts[i].x, xyz_size));
    fields[1].push_back(floatBytes(pts[i].y, xyz_size));
    fields[2].push_back(std::string("\x11\x22\x33\x44", 4));
    fields[3].push_back(floatBytes(pts[i].z, xyz_size));
    fields[4].push_back(floatBytes(0.5, 8) + floatBytes(-1, 8) + floatBytes(kNaN, 8));
    fields[5].push_back(std::string("\x07\x00", 2));
  }
  if (kind == "ascii") {
    char line[256];
    for (const TestPoint& p : pts) {
      std::snprintf(line, sizeof line, "%.9g %.9g 1144201745 %.9g 0.5 -1 nan 7\n", p.x, p.y, p.z);
      h += line;
    }
    return h;
  }
  std::string body;
  if (kind == "binary_compressed") {
    for (auto& f : fields)
      for (auto& v : f) body += v;
    const std::string packed = lzfCompress(body);
    const uint32_t sizes[2] = {static_cast<uint32_t>(packed.size()), static_cast<uint32_t>(body.size())};
    return h + std::string(reinterpret_cast<const char*>(sizes), 8) + packed;
  }
  for (size_t i = 0; i < pts.size(); ++i)
    for (auto& f : fields) body += f[i];
  return h + body;
}

std::vector<Eigen::Vector3d> parse(const std::string& file, size_t max_points = 1000000) {
  return parsePcd(reinterpret_cast<const uint8_t*>(file.data()), file.size(), 1000000, max_points);
}

std::string fieldOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const SensorError& e) {
    return e.field;
  }
  return "(none)";
}

std::vector<TestPoint> samplePoints() {
  return {{0.25, -0.5, 1.0}, {kNaN, 0.1, 0.2}, {1e-3, 2.5, -0.125}, {0.1, 0.2, kNaN}, {-3.75, 0.0625, 0.3}};
}

TEST(Pcd, EveryDataKindGivesTheSameFinitePointsWithOtherFieldsSkipped) {
  for (int size : {4, 8}) {
    std::vector<Eigen::Vector3d> want;
    for (const TestPoint& p : samplePoints())
      if (std::isfinite(p.x) && std::isfinite(p.z)) {
        const auto r = [&](double v) { return size == 4 ? static_cast<double>(static_cast<float>(v)) : v; };
        want.emplace_back(r(p.x), r(p.y), r(p.z));
      }
    ASSERT_EQ(want.size(), 3u);
    for (const char* kind : {"ascii", "binary", "binary_compressed"}) {
      const std::vector<Eigen::Vector3d> got = parse(pcd(samplePoints(), kind, size));
      ASSERT_EQ(got.size(), want.size()) << kind;
      for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(got[i], want[i]) << kind << " point " << i;
    }
  }
}

TEST(Pcd, RefusesLyingHeadersTruncationCorruptionAndMissingFields) {
  const std::vector<TestPoint> pts = samplePoints();
  EXPECT_EQ(fieldOf([&] { parse(pcd(pts, "binary", 4, "POINTS 4\n")); }), "POINTS");
  EXPECT_EQ(fieldOf([&] { parse(pcd(pts, "ascii", 4, "POINTS 6\n")); }), "POINTS");
  EXPECT_EQ(fieldOf([&] { parse(pcd(pts, "lzma")); }), "DATA");
  for (const char* kind : {"ascii", "binary", "binary_compressed"}) {
    const std::string whole = pcd(pts, kind);
    EXPECT_EQ(fieldOf([&] { parse(whole.substr(0, whole.size() - 9)); }), "data") << kind;
    EXPECT_EQ(fieldOf([&] { parse(whole); }), "(none)") << kind;
  }
  std::string corrupt = pcd(pts, "binary_compressed");
  const size_t block = corrupt.find("DATA binary_compressed\n") + 23 + 8;
  corrupt[block] = static_cast<char>(0x3f);  // a back reference as the first byte: before the output's start
  EXPECT_EQ(fieldOf([&] { parse(corrupt); }), "data");
  std::string no_z = pcd(pts, "binary");
  no_z.replace(no_z.find("rgb z"), 5, "rgb w");
  EXPECT_EQ(fieldOf([&] { parse(no_z); }), "FIELDS");
  std::string int_x = pcd(pts, "binary");
  int_x.replace(int_x.find("TYPE F"), 6, "TYPE I");
  EXPECT_EQ(fieldOf([&] { parse(int_x); }), "x");
  EXPECT_EQ(fieldOf([&] { parse("VERSION 0.7\nFIELDS x y z\n"); }), "DATA");
  EXPECT_EQ(fieldOf([&] { parse(pcd(pts, "binary"), 2); }), "points");
}

TEST(Pcd, ACompressedBlockTooShortForItsSizeIsRefusedAndTheDensestValidOneIsNot) {
  const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000\nHEIGHT 1\nDATA binary_compressed\n";
  const uint32_t sizes[2] = {4, 12000000};  // 4 bytes can give at most 352
  const std::string lying =
      head + std::string(reinterpret_cast<const char*>(sizes), 8) + std::string("\x00\x00\xe0\xff", 4);
  EXPECT_EQ(fieldOf([&] { parse(lying); }), "data");
  // All-zero points: one literal, then back references of 264 bytes, the format's densest.
  const std::vector<TestPoint> zeros(3000, TestPoint{0, 0, 0});
  std::string dense = pcd(zeros, "binary_compressed");
  EXPECT_EQ(parse(dense).size(), 3000u);
}

TEST(Pcd, NeverReadsPastAnyPrefixOfAValidFile) {
  // Run under AddressSanitizer (the fuzz build), a read past the buffer would abort; here each prefix
  // is a separate allocation of exactly its size, and each either parses or names what is wrong.
  for (const char* kind : {"ascii", "binary", "binary_compressed"}) {
    const std::string whole = pcd(samplePoints(), kind);
    for (size_t n = 0; n < whole.size(); ++n) {
      std::vector<uint8_t> prefix(whole.begin(), whole.begin() + n);
      try {
        parsePcd(prefix.data(), prefix.size(), 1000, 1000);
      } catch (const SensorError&) {}
    }
  }
}

// The pinhole camera written out per axis, the pose applied as R = quaternion matrix by hand.
Eigen::Vector3d expected(double u, double v, double z, const DepthImage& im) {
  const double cam[3] = {(u - im.cx) * z / im.fx, (v - im.cy) * z / im.fy, z};
  const double w = im.pose.orientation[0], x = im.pose.orientation[1], y = im.pose.orientation[2],
               q = im.pose.orientation[3];
  const double r[3][3] = {{1 - 2 * (y * y + q * q), 2 * (x * y - q * w), 2 * (x * q + y * w)},
                          {2 * (x * y + q * w), 1 - 2 * (x * x + q * q), 2 * (y * q - x * w)},
                          {2 * (x * q - y * w), 2 * (y * q + x * w), 1 - 2 * (x * x + y * y)}};
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * cam[0] + r[i][1] * cam[1] + r[i][2] * cam[2] + im.pose.position[i];
  return out;
}

DepthImage camera(size_t w, size_t h) {
  DepthImage im;
  im.width = w;
  im.height = h;
  im.fx = 525;
  im.fy = 520;
  im.cx = w / 2.0 - 0.5;
  im.cy = h / 2.0 + 0.25;
  const double n = std::sqrt(0.9 * 0.9 + 0.1 * 0.1 + 0.3 * 0.3 + 0.2 * 0.2);
  im.pose.orientation[0] = 0.9 / n, im.pose.orientation[1] = 0.1 / n, im.pose.orientation[2] = -0.3 / n;
  im.pose.orientation[3] = 0.2 / n;
  im.pose.position = Eigen::Vector3d(0.1, -0.2, 0.3);
  return im;
}

std::vector<Eigen::Vector3d> project(const DepthImage& im, const std::string& bytes, size_t max_points = 1 << 20) {
  return projectDepthImage(im, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), 1 << 22, max_points);
}

TEST(DepthImage, Uint16PixelsProjectThroughThePinholeAndThePoseSkippingNoReturns) {
  DepthImage im = camera(7, 5);
  im.depth_scale = 0.002;
  im.min_depth = 0.1;
  im.max_depth = 2.0;
  std::string bytes;
  std::vector<Eigen::Vector3d> want;
  for (size_t v = 0; v < im.height; ++v)
    for (size_t u = 0; u < im.width; ++u) {
      const unsigned units = (u + v) % 4 == 0 ? 0 : (v * 7 + u) * 37;  // 0 is no return; 40 units is below min_depth
      bytes.push_back(static_cast<char>(units & 0xff));
      bytes.push_back(static_cast<char>(units >> 8));
      const double z = units * 0.002;
      if (units != 0 && z >= 0.1 && z <= 2.0) want.push_back(expected(u, v, z, im));
    }
  const std::vector<Eigen::Vector3d> got = project(im, bytes);
  ASSERT_EQ(got.size(), want.size());
  ASSERT_GT(want.size(), 10u);
  for (size_t i = 0; i < want.size(); ++i) EXPECT_LT((got[i] - want[i]).norm(), 1e-12) << i;
}

TEST(DepthImage, Float32MetresWithNaNsAndAStride) {
  DepthImage im = camera(6, 6);
  im.encoding = DepthEncoding::Float32;
  im.stride = 2;
  std::string bytes;
  std::vector<Eigen::Vector3d> want;
  for (size_t v = 0; v < 6; ++v)
    for (size_t u = 0; u < 6; ++u) {
      const float z = u == 2 && v == 2   ? std::numeric_limits<float>::quiet_NaN()
                      : u == 4 && v == 0 ? std::numeric_limits<float>::infinity()
                                         : 0.5f + 0.125f * (u + v);
      bytes += floatBytes(z, 4);
      if (u % 2 == 0 && v % 2 == 0 && std::isfinite(z)) want.push_back(expected(u, v, z, im));  // NaN, inf: none
    }
  const std::vector<Eigen::Vector3d> got = project(im, bytes);
  ASSERT_EQ(got.size(), 7u);
  for (size_t i = 0; i < want.size(); ++i) EXPECT_LT((got[i] - want[i]).norm(), 1e-12) << i;
}

TEST(DepthImage, RefusesBadMetadataNamingTheField) {
  const std::string bytes(4 * 3 * 2, '\x01');
  auto fails = [&](const std::function<void(DepthImage&)>& change, size_t size = 24) {
    DepthImage im = camera(4, 3);
    change(im);
    return fieldOf([&] { project(im, bytes.substr(0, size)); });
  };
  EXPECT_EQ(fails([](DepthImage&) {}), "(none)");
  EXPECT_EQ(fails([](DepthImage&) {}, 23), "data");
  EXPECT_EQ(fails([](DepthImage& im) { im.encoding = DepthEncoding::Float32; }), "data");
  EXPECT_EQ(fails([](DepthImage& im) { im.fx = 0; }), "fx");
  EXPECT_EQ(fails([](DepthImage& im) { im.fy = -1; }), "fy");
  EXPECT_EQ(fails([](DepthImage& im) { im.fx = std::numeric_limits<double>::infinity(); }), "fx");
  EXPECT_EQ(fails([](DepthImage& im) { im.cx = kNaN; }), "cx");
  EXPECT_EQ(fails([](DepthImage& im) { im.fx = 1e-300; }), "fx");  // would project beyond double's range
  EXPECT_EQ(fails([](DepthImage& im) { im.depth_scale = 1e300; }), "depth_scale");
  EXPECT_EQ(fails([](DepthImage& im) { im.depth_scale = 0; }), "depth_scale");
  EXPECT_EQ(fails([](DepthImage& im) { im.pose.orientation[0] *= 1.00001; }), "pose.orientation");
  EXPECT_EQ(fails([](DepthImage& im) { im.pose.orientation[0] *= 1 + 5e-7; }), "(none)");  // normalised within 1e-6
  EXPECT_EQ(fails([](DepthImage& im) { im.pose.orientation[2] = kNaN; }), "pose.orientation");
  EXPECT_EQ(fails([](DepthImage& im) { im.pose.position[1] = kNaN; }), "pose.position");
  EXPECT_EQ(fails([](DepthImage& im) { im.width = 0; }), "width");
  EXPECT_EQ(fails([](DepthImage& im) { im.stride = 0; }), "stride");
  EXPECT_EQ(fails([](DepthImage& im) { im.max_depth = im.min_depth; }), "max_depth");
  DepthImage im = camera(4, 3);
  EXPECT_EQ(fieldOf([&] { project(im, bytes, 11); }), "points");
  EXPECT_EQ(fieldOf([&] { projectDepthImage(im, reinterpret_cast<const uint8_t*>(bytes.data()), 24, 11, 100); }),
            "width");
}

// Every pixel of a full VGA frame, in row order (its speed is roadmap-prepare-bench's figure, not a test's).
TEST(DepthImage, AVgaFrameProjectsEveryPixelInRowOrder) {
  DepthImage im = camera(640, 480);
  std::string bytes(640 * 480 * 2, '\0');
  for (size_t i = 0; i < 640 * 480; ++i) bytes[2 * i] = static_cast<char>(i % 251), bytes[2 * i + 1] = 3;
  const std::vector<Eigen::Vector3d> got = project(im, bytes);
  ASSERT_EQ(got.size(), 640u * 480u);
  for (size_t i : {size_t{0}, size_t{641}, size_t{640 * 480 - 1}}) {
    const double z = (3 * 256 + static_cast<double>(i % 251)) * im.depth_scale;
    EXPECT_LT((got[i] - expected(i % 640, i / 640, z, im)).norm(), 1e-12) << "pixel " << i;
  }
}

}  // namespace
}  // namespace roadmap::sensors
