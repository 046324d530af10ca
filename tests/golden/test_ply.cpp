// Tests of the 3DGS PLY import/export (Gaussian-map checkpoints and final maps of the SLAM run).
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rtgs/golden/ply.hpp"

using namespace rtgs::golden;

namespace {

GaussianMap<float> random_map(size_t n, int degree, bool iso, unsigned seed) {
  std::mt19937 r(seed);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  GaussianMap<float> m;
  m.sh_degree = degree;
  m.isotropic = iso;
  m.resize(n);
  for (ParamGroup g : kAllGroups)
    for (float& v : m.group(g)) v = u(r);
  if (n > 0) {
    m.xyz[0] = 1e-30f;  // subnormal-ish / extreme values survive too
    m.opacity[0] = -0.0f;
  }
  return m;
}

void require_identical(const GaussianMap<float>& a, const GaussianMap<float>& b) {
  REQUIRE(a.sh_degree == b.sh_degree);
  REQUIRE(a.isotropic == b.isotropic);
  REQUIRE(a.size() == b.size());
  for (ParamGroup g : kAllGroups) {
    const auto& x = a.group(g);
    const auto& y = b.group(g);
    REQUIRE(x.size() == y.size());
    INFO("group " << group_name(g));
    CHECK((x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0));
  }
}

std::string f32(float f) {
  char b[4];
  std::memcpy(b, &f, 4);  // test host is little endian (checked below)
  return std::string(b, 4);
}

const char* kMinimalProps =
    "property float x\nproperty float y\nproperty float z\n"
    "property float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\n"
    "property float opacity\nproperty float scale_0\nproperty float scale_1\nproperty float scale_2\n"
    "property float rot_0\nproperty float rot_1\nproperty float rot_2\nproperty float rot_3\n";

// A valid binary file with the minimal property set and n vertices of value v.
std::string minimal_binary(int n, float v = 0.5f, const std::string& count = "") {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                  (count.empty() ? std::to_string(n) : count) +
                  "\n" + kMinimalProps + "end_header\n";
  for (int i = 0; i < n * 14; ++i) s += f32(v);
  return s;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_ply(bytes, "test.ply");
  } catch (const PlyError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("ply: binary round trip is bit-exact", "[ply]") {
  {
    const uint32_t one = 1;
    unsigned char b;
    std::memcpy(&b, &one, 1);
    REQUIRE(b == 1);  // little-endian host assumed by the f32() test helper only
  }
  for (int degree : {0, 1, 2, 3})
    for (bool iso : {false, true}) {
      INFO("degree " << degree << " isotropic " << iso);
      const GaussianMap<float> m = random_map(37, degree, iso, unsigned(degree * 2 + iso));
      const std::string bytes = serialize_ply(m);
      require_identical(m, parse_ply(bytes));
    }
  SECTION("empty map") {
    GaussianMap<float> e;
    e.sh_degree = 3;
    const GaussianMap<float> r = parse_ply(serialize_ply(e));
    CHECK(r.size() == 0);
    CHECK(r.sh_degree == 3);
  }
  SECTION("ascii writer round trips exactly too") {
    const GaussianMap<float> m = random_map(11, 3, false, 77);
    require_identical(m, parse_ply(serialize_ply(m, PlyFormat::ascii)));
  }
}

TEST_CASE("ply: writer emits the standard 3DGS header and normals 0", "[ply]") {
  GaussianMap<float> m = random_map(2, 1, false, 5);
  const std::string s = serialize_ply(m);
  std::string expect = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"})
    expect += std::string("property float ") + p + "\n";
  for (int i = 0; i < 9; ++i) expect += "property float f_rest_" + std::to_string(i) + "\n";
  expect += "property float opacity\n";
  for (int i = 0; i < 3; ++i) expect += "property float scale_" + std::to_string(i) + "\n";
  for (int i = 0; i < 4; ++i) expect += "property float rot_" + std::to_string(i) + "\n";
  expect += "end_header\n";
  REQUIRE(s.compare(0, expect.size(), expect) == 0);
  const size_t rec = 3 + 3 + 3 + 9 + 1 + 3 + 4;
  REQUIRE(s.size() == expect.size() + 2 * rec * 4);
  const char* body = s.data() + expect.size();
  for (int i = 0; i < 2; ++i)
    for (int k = 3; k < 6; ++k) {
      float f;
      std::memcpy(&f, body + (size_t(i) * rec + size_t(k)) * 4, 4);
      CHECK(f == 0.0f);
    }
  // f_rest channel-major in the file: f_rest_(ch*K + k) = map.f_rest[k*3 + ch], K = 3.
  for (int ch = 0; ch < 3; ++ch)
    for (int k = 0; k < 3; ++k) {
      float f;
      std::memcpy(&f, body + (size_t(1) * rec + 9 + size_t(ch * 3 + k)) * 4, 4);
      CHECK(f == m.f_rest[size_t(1) * 9 + size_t(k * 3 + ch)]);
    }
  SECTION("isotropic writes scale_0 only; degree 0 writes no f_rest") {
    GaussianMap<float> iso = random_map(1, 0, true, 6);
    const std::string t = serialize_ply(iso);
    CHECK(t.find("scale_0") != std::string::npos);
    CHECK(t.find("scale_1") == std::string::npos);
    CHECK(t.find("f_rest") == std::string::npos);
    const GaussianMap<float> back = parse_ply(t);
    CHECK(back.isotropic);
    CHECK(back.sh_degree == 0);
  }
  SECTION("non-finite values and inconsistent maps are refused") {
    GaussianMap<float> bad = m;
    bad.opacity[1] = std::nanf("");
    CHECK_THROWS_WITH(serialize_ply(bad, PlyFormat::binary_little_endian, "out.ply"),
                      Catch::Contains("out.ply") && Catch::Contains("vertex 1") && Catch::Contains("opacity"));
    GaussianMap<float> bad2 = m;
    bad2.rotation.pop_back();
    CHECK_THROWS_AS(serialize_ply(bad2), PlyError);
  }
}

TEST_CASE("ply: ascii files, any property order, other types and extra properties", "[ply]") {
  // Degree 1 (9 f_rest), properties shuffled, integer and double types, unknown scalar and list
  // properties, comments, CRLF line ends, and a non-vertex element before the vertices.
  std::string s =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info x\r\n"
      "element camera 2\r\nproperty float fx\r\nproperty list uchar int ids\r\n"
      "element vertex 2\r\n"
      "property double opacity\r\nproperty float rot_3\r\nproperty uchar red\r\nproperty float rot_0\r\n"
      "property float rot_1\r\nproperty float rot_2\r\nproperty int x\r\nproperty short y\r\nproperty float z\r\n"
      "property list uchar float extra\r\n";
  for (int i = 8; i >= 0; --i) s += "property float f_rest_" + std::to_string(i) + "\r\n";
  s += "property float scale_0\r\nproperty float f_dc_2\r\nproperty float f_dc_1\r\nproperty float f_dc_0\r\n"
       "property float nx\r\n"
       "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n";
  s += "500.5 3 1 2 3\r\n600 0\r\n";  // camera records
  // vertex 0: opacity rot3 red rot0 rot1 rot2 x y z extra(2) f_rest_8..0 scale_0 dc2 dc1 dc0 nx
  s += "0.25 4 255 1 2 3 -7 +12 1.5e-1 2 9.5 8.5 8 7 6 5 4 3 2 1 0 -2.5 0.3 0.2 0.1 nan\r\n";
  s += "  -1e2 0 0 1 0 0 0 0 0\n0 \t 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";  // tokens, not lines
  s += "3 0 1 2\r\n";  // face (ignored)
  const GaussianMap<float> m = parse_ply(s, "hand.ply");
  REQUIRE(m.size() == 2);
  CHECK(m.sh_degree == 1);
  CHECK(m.isotropic);
  CHECK(m.xyz[0] == -7.0f);
  CHECK(m.xyz[1] == 12.0f);
  CHECK(m.xyz[2] == 0.15f);
  CHECK(m.opacity[0] == 0.25f);
  CHECK(m.opacity[1] == -100.0f);
  CHECK(m.rotation[0] == 1.0f);
  CHECK(m.rotation[1] == 2.0f);
  CHECK(m.rotation[2] == 3.0f);
  CHECK(m.rotation[3] == 4.0f);
  CHECK(m.f_dc[0] == 0.1f);
  CHECK(m.f_dc[2] == 0.3f);
  CHECK(m.scaling[0] == -2.5f);
  // f_rest_j = j in the file; map[k*3 + ch] = file[ch*K + k], K = 3.
  for (int k = 0; k < 3; ++k)
    for (int ch = 0; ch < 3; ++ch) CHECK(m.f_rest[size_t(k * 3 + ch)] == float(ch * 3 + k));
  for (float v : std::vector<float>(m.f_rest.begin() + 9, m.f_rest.end())) CHECK(v == 0.0f);
}

TEST_CASE("ply: binary with mixed types, lists and a leading element", "[ply]") {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement meta 2\nproperty uchar a\nproperty list uchar short l\n"
      "element vertex 1\nproperty double x\nproperty int y\nproperty uchar z\nproperty list uint uchar junk\n"
      "property float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\nproperty float opacity\n"
      "property float scale_0\nproperty float scale_1\nproperty float scale_2\nproperty float rot_0\n"
      "property float rot_1\nproperty float rot_2\nproperty float rot_3\nend_header\n";
  // meta: a=7, l=[1,2]; a=8, l=[]
  s += std::string("\x07\x02\x01\x00\x02\x00", 6) + std::string("\x08\x00", 2);
  const double x = -0.125;
  char xb[8];
  std::memcpy(xb, &x, 8);
  s += std::string(xb, 8);
  s += std::string("\xfe\xff\xff\xff", 4);  // int -2
  s += std::string("\xc8", 1);              // uchar 200
  s += std::string("\x03\x00\x00\x00\x01\x02\x03", 7);
  for (int i = 0; i < 11; ++i) s += f32(float(i) + 0.5f);
  s += "trailing bytes are ignored";
  const GaussianMap<float> m = parse_ply(s);
  REQUIRE(m.size() == 1);
  CHECK(m.xyz[0] == -0.125f);
  CHECK(m.xyz[1] == -2.0f);
  CHECK(m.xyz[2] == 200.0f);
  CHECK(m.f_dc[0] == 0.5f);
  CHECK(m.opacity[0] == 3.5f);
  CHECK(m.scaling[2] == 6.5f);
  CHECK(m.rotation[3] == 10.5f);
  CHECK_FALSE(m.isotropic);
}

TEST_CASE("ply: malformed files raise PlyError naming the file and the problem", "[ply]") {
  using Catch::Contains;
  const auto expect = [](const std::string& bytes, const std::string& what) {
    const std::string e = error_of(bytes);
    INFO("error: " << e);
    CHECK(e.find("test.ply") != std::string::npos);
    CHECK(e.find(what) != std::string::npos);
  };
  CHECK_NOTHROW(parse_ply(minimal_binary(3)));
  SECTION("not a PLY") {
    expect("", "not a PLY");
    expect("PLY\n", "not a PLY");
    expect("\x89PNG\r\n\x1a\n", "not a PLY");
  }
  SECTION("formats") {
    std::string s = minimal_binary(1);
    expect(std::string(s).replace(s.find("binary_little_endian"), 20, "binary_big_endian"), "binary_big_endian");
    expect(std::string(s).replace(s.find("binary_little_endian"), 20, "utf8"), "unknown format");
    expect(std::string(s).replace(s.find("1.0"), 3, "2.0"), "version");
    expect("ply\nelement vertex 0\n" + std::string(kMinimalProps) + "end_header\n", "missing format");
  }
  SECTION("missing required properties are named") {
    std::string h = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float z\n"
                    "property float scale_0\nproperty float scale_2\nend_header\n";
    const std::string e = error_of(h);
    CHECK_THAT(e, Contains("missing required vertex properties") && Contains("y") && Contains("f_dc_0") &&
                      Contains("opacity") && Contains("scale_1") && Contains("rot_3"));
    std::string fr = "ply\nformat ascii 1.0\nelement vertex 0\n" + std::string(kMinimalProps);
    for (int i = 0; i < 9; ++i) fr += "property float f_rest_" + std::to_string(i == 4 ? 9 : i) + "\n";
    expect(fr + "end_header\n", "f_rest_4");
    std::string f5 = "ply\nformat ascii 1.0\nelement vertex 0\n" + std::string(kMinimalProps);
    for (int i = 0; i < 5; ++i) f5 += "property float f_rest_" + std::to_string(i) + "\n";
    expect(f5 + "end_header\n", "f_rest count 5");
    expect("ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
           "no 'vertex' element");
    std::string lst = "ply\nformat ascii 1.0\nelement vertex 0\nproperty list uchar float x\n" +
                      std::string(kMinimalProps).substr(17) + "end_header\n";
    expect(lst, "must be a scalar");
  }
  SECTION("bad element counts") {
    expect(minimal_binary(0, 0.5f, "-1"), "bad element count");
    expect(minimal_binary(0, 0.5f, "abc"), "bad element count");
    expect(minimal_binary(0, 0.5f, "99999999999999999999"), "bad element count");
    expect(minimal_binary(0, 0.5f, "1.5"), "bad element count");
    expect("ply\nformat ascii 1.0\nelement vertex\nend_header\n", "malformed element");
  }
  SECTION("truncated bodies say how many vertices were expected and present") {
    std::string s = minimal_binary(5);
    s.resize(s.size() - 3);
    expect(s, "expected 5 vertices");
    expect(s, "only 4 complete");
    expect(minimal_binary(0, 0.5f, "4000000000"), "expected 4000000000 vertices");
    std::string a = "ply\nformat ascii 1.0\nelement vertex 3\n" + std::string(kMinimalProps) + "end_header\n";
    for (int i = 0; i < 14 * 2 + 5; ++i) a += "1 ";
    expect(a, "expected 3 vertices, only 2 complete");
    std::string lead = "ply\nformat binary_little_endian 1.0\nelement pre 10\nproperty list uchar int l\n"
                       "element vertex 1\n" + std::string(kMinimalProps) + "end_header\n\x05";
    expect(lead, "truncated body in element 'pre'");
  }
  SECTION("non-numeric and out-of-range ascii values") {
    std::string a = "ply\nformat ascii 1.0\nelement vertex 2\n" + std::string(kMinimalProps) + "end_header\n";
    std::string ok;
    for (int i = 0; i < 14; ++i) ok += "1 ";
    std::string bad = ok + "1 2 3 4 zz 6 7 8 9 10 11 12 13 14\n";
    expect(a + bad, "vertex 1 property 'f_dc_1': non-numeric value 'zz'");
    expect(a + ok + "1 2 3 4 5 6 7 8 9 10 11 12 13 1.0.0\n", "non-numeric value '1.0.0'");
    std::string ai = "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar x\n" +
                     std::string(kMinimalProps).substr(17) + "end_header\n";
    expect(ai + "300 1 1 1 1 1 1 1 1 1 1 1 1 1\n", "out of range for uchar");
    expect(ai + "2.5 1 1 1 1 1 1 1 1 1 1 1 1 1\n", "non-numeric value '2.5'");
  }
  SECTION("NaN / Inf name the vertex and property") {
    std::string a = "ply\nformat ascii 1.0\nelement vertex 2\n" + std::string(kMinimalProps) + "end_header\n";
    std::string ok;
    for (int i = 0; i < 14; ++i) ok += "1 ";
    expect(a + ok + "\n1 1 1 1 1 1 1 1 1 1 1 1 nan 1\n", "vertex 1 property 'rot_2' is not a finite float");
    expect(a + ok + "\n1 1 1 1 1 1 -inf 1 1 1 1 1 1 1\n", "vertex 1 property 'opacity'");
    expect(a + ok + "\n1 1 1 1 1 1 1 1e300 1 1 1 1 1 1\n", "vertex 1 property 'scale_0'");
    std::string b = minimal_binary(3);
    const float inf = std::numeric_limits<float>::infinity();
    b.replace(b.size() - 14 * 4 + 2 * 4, 4, f32(inf));  // vertex 2, third property (z)
    expect(b, "vertex 2 property 'z'");
    std::string c = minimal_binary(2);
    c.replace(c.size() - 4, 4, f32(std::nanf("")));
    expect(c, "vertex 1 property 'rot_3'");
  }
  SECTION("header structure") {
    expect("ply\nformat ascii 1.0\nelement vertex 0\n", "no end_header");
    expect("ply\nformat ascii 1.0\n" + std::string(70000, 'c'), "header too long");
    std::string longc = "ply\nformat ascii 1.0\n";
    while (longc.size() < 70000) longc += "comment padding padding padding\n";
    expect(longc + "end_header\n", "header too long");
    expect("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property line before any element");
    expect("ply\nformat ascii 1.0\nelement vertex 0\nproperty half x\nend_header\n", "unknown property type 'half'");
    expect("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float x\nend_header\n",
           "duplicate property 'x'");
    expect("ply\nformat ascii 1.0\nelement vertex 0\nelement vertex 0\nend_header\n", "more than one 'vertex'");
    expect("ply\nformat ascii 1.0\nhello world\nend_header\n", "unexpected header line 'hello world'");
    expect("ply\nformat ascii 1.0\nelement vertex 0\nproperty list float float x\nend_header\n",
           "list count type must be an integer");
  }
}

TEST_CASE("ply: random corruption only ever raises PlyError", "[ply]") {
  const std::string good = serialize_ply(random_map(6, 1, false, 9));
  const std::string good_ascii = serialize_ply(random_map(3, 0, true, 10), PlyFormat::ascii);
  std::mt19937 r(12345);
  int parsed = 0, rejected = 0;
  for (int it = 0; it < 3000; ++it) {
    std::string s = (it % 2) ? good : good_ascii;
    const int kind = int(r() % 3);
    if (kind == 0) {
      s.resize(r() % (s.size() + 1));
    } else {
      const int flips = 1 + int(r() % 4);
      for (int k = 0; k < flips; ++k) {
        // Bias the mutations towards the header, where the parser has most branches.
        const size_t hdr = s.find("end_header") + 11;
        const size_t pos = (r() % 2) ? r() % hdr : r() % s.size();
        s[pos] = (kind == 1) ? char(r() & 0xff) : " \n0123456789-.e"[r() % 15];
      }
    }
    try {
      const GaussianMap<float> m = parse_ply(s);
      m.check();
      ++parsed;
    } catch (const PlyError&) {
      ++rejected;
    }
  }
  CHECK(parsed > 0);
  CHECK(rejected > 0);
}

TEST_CASE("ply: read_ply / write_ply through files", "[ply]") {
  const std::string path = "/tmp/rtgs_ply_test_" + std::to_string(std::random_device{}()) + ".ply";
  const GaussianMap<float> m = random_map(20, 3, false, 21);
  write_ply(path, m);
  require_identical(m, read_ply(path));
  write_ply(path, m, PlyFormat::ascii);
  require_identical(m, read_ply(path));
  std::remove(path.c_str());
  CHECK_THROWS_WITH(read_ply(path), Catch::Contains(path) && Catch::Contains("cannot open"));
  CHECK_THROWS_WITH(write_ply("/nonexistent-dir/x.ply", m), Catch::Contains("/nonexistent-dir/x.ply"));
}

TEST_CASE("ply: hostile headers fail fast, without huge allocations (issue 8)", "[ply]") {
  using Catch::Contains;
  // An element of 2^32-1 records with no properties before the vertices used to cost ~5 s of
  // empty loop iterations per element (a hang with many such elements).
  std::string empty_el = "ply\nformat binary_little_endian 1.0\n";
  for (int i = 0; i < 50; ++i) empty_el += "element e" + std::to_string(i) + " 4294967295\n";
  empty_el += "element vertex 0\n" + std::string(kMinimalProps) + "end_header\n";
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(parse_ply(empty_el, "test.ply").size() == 0);
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 1.0);
  // Leading fixed-size records longer than the file: rejected before the vertex storage is
  // reserved for the declared 4e9 vertices.
  const std::string lead = "ply\nformat binary_little_endian 1.0\nelement pre 100\nproperty uchar q\n"
                           "element vertex 4000000000\n" + std::string(kMinimalProps) + "end_header\n" +
                           std::string(10, 'x');
  CHECK_THAT(error_of(lead), Contains("test.ply") && Contains("the elements before 'vertex' need 100 bytes, only 10"));
}

TEST_CASE("ply: a folder or unreadable path is a PlyError naming it (issue 8)", "[ply]") {
  const std::string dir = "/tmp/rtgs_ply_dir_" + std::to_string(std::random_device{}()) + ".ply";
  REQUIRE(std::filesystem::create_directory(dir));
  CHECK_THROWS_AS(read_ply(dir), PlyError);
  CHECK_THROWS_WITH(read_ply(dir), Catch::Contains("PLY '" + dir + "': read error"));
  std::filesystem::remove(dir);
}
