// 3DGS PLY import/export (binary little endian and ascii) for Gaussian-map checkpoints and
// final reconstructions of the SLAM run.
#include "rtgs/golden/ply.hpp"

#include <array>
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cstdlib>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>
#include <vector>

namespace rtgs::golden {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& msg) {
  throw PlyError("PLY '" + name + "': " + msg);
}

// Printable, length-limited excerpt of untrusted text for error messages.
std::string excerpt(std::string_view s, size_t max_len = 40) {
  std::string o;
  for (size_t i = 0; i < s.size() && i < max_len; ++i) {
    const unsigned char ch = static_cast<unsigned char>(s[i]);
    o += (std::isprint(ch) ? char(ch) : '?');
  }
  if (s.size() > max_len) o += "...";
  return o;
}

enum class Kind { i8, u8, i16, u16, i32, u32, f32, f64 };
struct Type {
  Kind kind = Kind::f32;
  int size = 4;
  const char* name = "float";
  bool is_float() const { return kind == Kind::f32 || kind == Kind::f64; }
};

bool type_from_name(const std::string& s, Type& t) {
  static const struct { const char* a; const char* b; Kind k; int size; } table[] = {
      {"char", "int8", Kind::i8, 1},     {"uchar", "uint8", Kind::u8, 1},   {"short", "int16", Kind::i16, 2},
      {"ushort", "uint16", Kind::u16, 2}, {"int", "int32", Kind::i32, 4},    {"uint", "uint32", Kind::u32, 4},
      {"float", "float32", Kind::f32, 4}, {"double", "float64", Kind::f64, 8}};
  for (const auto& e : table)
    if (s == e.a || s == e.b) {
      t.kind = e.k;
      t.size = e.size;
      t.name = e.a;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  bool is_list = false;
  Type type;        // scalar type or list item type
  Type count_type;  // list only
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};
struct Header {
  PlyFormat format = PlyFormat::binary_little_endian;
  std::vector<Element> elements;
  size_t body = 0;  // offset of the first body byte
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream is(line);
  std::string s;
  while (is >> s) t.push_back(s);
  return t;
}

Header parse_header(const std::string& b, const std::string& name) {
  size_t pos;
  if (b.compare(0, 4, "ply\n") == 0) pos = 4;
  else if (b.compare(0, 5, "ply\r\n") == 0) pos = 5;
  else fail(name, "not a PLY file (missing 'ply' magic line)");
  Header h;
  bool have_format = false;
  for (;;) {
    if (pos >= b.size()) fail(name, "no end_header (file ends inside the header)");
    size_t eol = b.find('\n', pos);
    if (eol == std::string::npos) eol = b.size();
    if (eol > kPlyMaxHeaderBytes)
      fail(name, "header too long (no end_header in the first " + std::to_string(kPlyMaxHeaderBytes) + " bytes)");
    if (eol == b.size()) fail(name, "no end_header (file ends inside the header)");
    std::string line = b.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    const auto tok = split(line);
    if (tok.empty()) continue;
    const std::string& kw = tok[0];
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") break;
    if (kw == "format") {
      if (tok.size() != 3) fail(name, "malformed format line '" + excerpt(line) + "'");
      if (have_format) fail(name, "more than one format line");
      if (tok[1] == "ascii") h.format = PlyFormat::ascii;
      else if (tok[1] == "binary_little_endian") h.format = PlyFormat::binary_little_endian;
      else if (tok[1] == "binary_big_endian")
        fail(name, "unsupported format 'binary_big_endian' (only ascii and binary_little_endian are read)");
      else fail(name, "unknown format '" + excerpt(tok[1]) + "'");
      if (tok[2] != "1.0") fail(name, "unsupported PLY version '" + excerpt(tok[2]) + "' (only 1.0)");
      have_format = true;
      continue;
    }
    if (kw == "element") {
      if (tok.size() != 3) fail(name, "malformed element line '" + excerpt(line) + "'");
      Element e;
      e.name = tok[1];
      const std::string& c = tok[2];
      bool ok = !c.empty() && c.size() <= 10;
      for (char ch : c) ok = ok && ch >= '0' && ch <= '9';
      if (ok) {
        e.count = std::stoull(c);
        ok = e.count <= 0xffffffffull;
      }
      if (!ok) fail(name, "bad element count '" + excerpt(c) + "' for element '" + excerpt(e.name) + "'");
      for (const Element& o : h.elements)
        if (o.name == e.name) fail(name, "more than one '" + excerpt(e.name) + "' element");
      h.elements.push_back(std::move(e));
      continue;
    }
    if (kw == "property") {
      if (h.elements.empty()) fail(name, "property line before any element: '" + excerpt(line) + "'");
      Property p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!type_from_name(tok[2], p.count_type)) fail(name, "unknown property type '" + excerpt(tok[2]) + "'");
        if (p.count_type.is_float()) fail(name, "list count type must be an integer type in '" + excerpt(line) + "'");
        if (!type_from_name(tok[3], p.type)) fail(name, "unknown property type '" + excerpt(tok[3]) + "'");
        p.name = tok[4];
      } else if (tok.size() == 3 && tok[1] != "list") {
        if (!type_from_name(tok[1], p.type)) fail(name, "unknown property type '" + excerpt(tok[1]) + "'");
        p.name = tok[2];
      } else {
        fail(name, "malformed property line '" + excerpt(line) + "'");
      }
      Element& e = h.elements.back();
      for (const Property& o : e.props)
        if (o.name == p.name)
          fail(name, "duplicate property '" + excerpt(p.name) + "' in element '" + excerpt(e.name) + "'");
      e.props.push_back(std::move(p));
      continue;
    }
    fail(name, "unexpected header line '" + excerpt(line) + "'");
  }
  if (!have_format) fail(name, "missing format line");
  h.body = pos;
  return h;
}

// --- value sources ------------------------------------------------------------------------------

enum class Rd { ok, eof, bad, range };

class BinarySource {
 public:
  BinarySource(const std::string& b, size_t pos) : b_(b), pos_(pos) {}
  size_t remaining() const { return b_.size() - pos_; }
  Rd read(const Type& t, double& out, std::string& /*bad*/) {
    if (remaining() < size_t(t.size)) return Rd::eof;
    uint64_t u = 0;
    for (int i = 0; i < t.size; ++i) u |= uint64_t(static_cast<unsigned char>(b_[pos_ + size_t(i)])) << (8 * i);
    pos_ += size_t(t.size);
    switch (t.kind) {
      case Kind::i8: out = double(int8_t(uint8_t(u))); break;
      case Kind::u8: out = double(uint8_t(u)); break;
      case Kind::i16: out = double(int16_t(uint16_t(u))); break;
      case Kind::u16: out = double(uint16_t(u)); break;
      case Kind::i32: out = double(int32_t(uint32_t(u))); break;
      case Kind::u32: out = double(uint32_t(u)); break;
      case Kind::f32: { uint32_t w = uint32_t(u); float f; std::memcpy(&f, &w, 4); out = double(f); break; }
      case Kind::f64: { double d; std::memcpy(&d, &u, 8); out = d; break; }
    }
    return Rd::ok;
  }
  Rd skip(const Type& t, uint64_t n) {
    if (n > remaining() / size_t(t.size)) return Rd::eof;
    pos_ += size_t(n) * size_t(t.size);
    return Rd::ok;
  }

 private:
  const std::string& b_;
  size_t pos_;
};

class AsciiSource {
 public:
  AsciiSource(const std::string& b, size_t pos) : b_(b), pos_(pos) {}
  Rd read(const Type& t, double& out, std::string& bad) {
    std::string_view tok;
    if (!next(tok)) return Rd::eof;
    std::string_view s = tok;
    if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (t.is_float()) {
      double d = 0;
      const auto r = std::from_chars(first, last, d);
      if (r.ptr != last || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
        bad = std::string(tok);
        return Rd::bad;
      }
      // Overflow (-> +-HUGE_VAL, rejected later as non-finite) or underflow (-> ~0): let strtod decide.
      if (r.ec == std::errc::result_out_of_range) d = std::strtod(std::string(s).c_str(), nullptr);
      out = d;
      return Rd::ok;
    }
    long long v = 0;
    const auto r = std::from_chars(first, last, v);
    if (r.ptr != last || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
      bad = std::string(tok);
      return Rd::bad;
    }
    long long lo = 0, hi = 0;
    switch (t.kind) {
      case Kind::i8: lo = INT8_MIN; hi = INT8_MAX; break;
      case Kind::u8: lo = 0; hi = UINT8_MAX; break;
      case Kind::i16: lo = INT16_MIN; hi = INT16_MAX; break;
      case Kind::u16: lo = 0; hi = UINT16_MAX; break;
      case Kind::i32: lo = INT32_MIN; hi = INT32_MAX; break;
      case Kind::u32: lo = 0; hi = UINT32_MAX; break;
      default: break;
    }
    if (r.ec == std::errc::result_out_of_range || v < lo || v > hi) {
      bad = std::string(tok);
      return Rd::range;
    }
    out = double(v);
    return Rd::ok;
  }
  Rd skip(const Type& t, uint64_t n) {
    double d;
    std::string bad;
    for (uint64_t i = 0; i < n; ++i) {
      const Rd r = read(t, d, bad);
      if (r != Rd::ok) return r;
    }
    return Rd::ok;
  }

 private:
  bool next(std::string_view& tok) {
    const size_t n = b_.size();
    while (pos_ < n && std::isspace(static_cast<unsigned char>(b_[pos_]))) ++pos_;
    if (pos_ >= n) return false;
    const size_t s = pos_;
    while (pos_ < n && !std::isspace(static_cast<unsigned char>(b_[pos_]))) ++pos_;
    tok = std::string_view(b_).substr(s, pos_ - s);
    return true;
  }
  const std::string& b_;
  size_t pos_;
};

// --- vertex property roles ----------------------------------------------------------------------

enum class Role { skip, xyz, dc, rest, opacity, scale, rot };
struct Slot {
  Role role = Role::skip;
  int index = 0;
};

// "prefix<digits>" -> index, or -1.
int suffix_index(const std::string& s, const char* prefix) {
  const size_t n = std::strlen(prefix);
  if (s.size() <= n || s.compare(0, n, prefix) != 0 || s.size() - n > 4) return -1;
  int v = 0;
  for (size_t i = n; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    v = v * 10 + (s[i] - '0');
  }
  if (s.size() - n > 1 && s[n] == '0') return -1;  // no leading zeros ("f_rest_01")
  return v;
}

Slot role_of(const std::string& p) {
  if (p == "x") return {Role::xyz, 0};
  if (p == "y") return {Role::xyz, 1};
  if (p == "z") return {Role::xyz, 2};
  if (p == "opacity") return {Role::opacity, 0};
  int i;
  if ((i = suffix_index(p, "f_dc_")) >= 0 && i < 3) return {Role::dc, i};
  if ((i = suffix_index(p, "f_rest_")) >= 0) return {Role::rest, i};
  if ((i = suffix_index(p, "scale_")) >= 0 && i < 3) return {Role::scale, i};
  if ((i = suffix_index(p, "rot_")) >= 0 && i < 4) return {Role::rot, i};
  return {};
}

template <class Src>
GaussianMap<float> read_body(Src& src, const Header& h, size_t vertex_el, const std::vector<Slot>& slots, int degree,
                             bool isotropic, size_t reserve, const std::string& name) {
  std::string bad;
  double d = 0;
  // Skip the elements before "vertex".
  for (size_t e = 0; e < vertex_el; ++e) {
    const Element& el = h.elements[e];
    if (el.props.empty()) continue;  // records of no properties take no bytes or tokens
    for (uint64_t r = 0; r < el.count; ++r)
      for (const Property& p : el.props) {
        Rd st;
        if (p.is_list) {
          st = src.read(p.count_type, d, bad);
          if (st == Rd::ok && d < 0) fail(name, "negative list count in element '" + excerpt(el.name) + "'");
          if (st == Rd::ok) st = src.skip(p.type, uint64_t(d));
        } else {
          st = src.skip(p.type, 1);
        }
        if (st == Rd::eof)
          fail(name, "truncated body in element '" + excerpt(el.name) + "' (before 'vertex'): expected " +
                         std::to_string(el.count) + " records, only " + std::to_string(r) + " present");
        if (st == Rd::bad || st == Rd::range)
          fail(name, "non-numeric or out-of-range value '" + excerpt(bad) + "' in element '" + excerpt(el.name) +
                         "' record " + std::to_string(r));
      }
  }
  const Element& ve = h.elements[vertex_el];
  const uint64_t n = ve.count;
  const int K = sh_rest_count(degree);
  GaussianMap<float> m;
  m.sh_degree = degree;
  m.isotropic = isotropic;
  for (ParamGroup g : kAllGroups) m.group(g).reserve(reserve * size_t(m.stride(g)));

  std::array<float, 3> xyz{}, dc{}, sc{};
  std::array<float, 4> rot{};
  std::array<float, 45> rest{};
  float op = 0;
  for (uint64_t v = 0; v < n; ++v) {
    for (size_t k = 0; k < ve.props.size(); ++k) {
      const Property& p = ve.props[k];
      Rd st;
      if (p.is_list) {
        st = src.read(p.count_type, d, bad);
        if (st == Rd::ok && d < 0)
          fail(name, "vertex " + std::to_string(v) + " property '" + excerpt(p.name) + "': negative list count");
        if (st == Rd::ok) st = src.skip(p.type, uint64_t(d));
      } else {
        st = src.read(p.type, d, bad);
      }
      if (st == Rd::eof)
        fail(name, "truncated body: expected " + std::to_string(n) + " vertices, only " + std::to_string(v) +
                       " complete");
      if (st == Rd::bad)
        fail(name, "vertex " + std::to_string(v) + " property '" + excerpt(p.name) + "': non-numeric value '" +
                       excerpt(bad) + "'");
      if (st == Rd::range)
        fail(name, "vertex " + std::to_string(v) + " property '" + excerpt(p.name) + "': value '" + excerpt(bad) +
                       "' out of range for " + (p.is_list ? p.count_type.name : p.type.name));
      const Slot s = slots[k];
      if (s.role == Role::skip) continue;
      if (!std::isfinite(d) || std::abs(d) > double(FLT_MAX)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%g", d);
        fail(name, "vertex " + std::to_string(v) + " property '" + p.name + "' is not a finite float (" + buf + ")");
      }
      const float f = float(d);
      switch (s.role) {
        case Role::xyz: xyz[size_t(s.index)] = f; break;
        case Role::dc: dc[size_t(s.index)] = f; break;
        case Role::rest: rest[size_t(s.index)] = f; break;
        case Role::opacity: op = f; break;
        case Role::scale: sc[size_t(s.index)] = f; break;
        case Role::rot: rot[size_t(s.index)] = f; break;
        case Role::skip: break;
      }
    }
    m.xyz.insert(m.xyz.end(), xyz.begin(), xyz.end());
    m.f_dc.insert(m.f_dc.end(), dc.begin(), dc.end());
    for (int k = 0; k < K; ++k)
      for (int ch = 0; ch < 3; ++ch) m.f_rest.push_back(rest[size_t(ch * K + k)]);  // file: channel-major
    m.opacity.push_back(op);
    m.scaling.insert(m.scaling.end(), sc.begin(), sc.begin() + (isotropic ? 1 : 3));
    m.rotation.insert(m.rotation.end(), rot.begin(), rot.end());
  }
  return m;
}

void put_f32(std::string& out, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  const char b[4] = {char(u & 0xff), char((u >> 8) & 0xff), char((u >> 16) & 0xff), char((u >> 24) & 0xff)};
  out.append(b, 4);
}

}  // namespace

GaussianMap<float> parse_ply(const std::string& bytes, const std::string& name) {
  const Header h = parse_header(bytes, name);
  size_t vertex_el = h.elements.size();
  for (size_t e = 0; e < h.elements.size(); ++e)
    if (h.elements[e].name == "vertex") { vertex_el = e; break; }
  if (vertex_el == h.elements.size()) fail(name, "no 'vertex' element");
  const Element& ve = h.elements[vertex_el];

  // Map properties to roles and check the required ones.
  std::vector<Slot> slots;
  bool seen_xyz[3] = {}, seen_dc[3] = {}, seen_scale[3] = {}, seen_rot[4] = {}, seen_op = false;
  std::vector<int> rest_idx;
  for (const Property& p : ve.props) {
    Slot s = role_of(p.name);
    if (s.role != Role::skip && p.is_list) fail(name, "property '" + p.name + "' must be a scalar, not a list");
    switch (s.role) {
      case Role::xyz: seen_xyz[s.index] = true; break;
      case Role::dc: seen_dc[s.index] = true; break;
      case Role::scale: seen_scale[s.index] = true; break;
      case Role::rot: seen_rot[s.index] = true; break;
      case Role::opacity: seen_op = true; break;
      case Role::rest: rest_idx.push_back(s.index); break;
      case Role::skip: break;
    }
    slots.push_back(s);
  }
  std::vector<std::string> missing;
  for (int i = 0; i < 3; ++i) if (!seen_xyz[i]) missing.push_back(std::string(1, char('x' + i)));
  for (int i = 0; i < 3; ++i) if (!seen_dc[i]) missing.push_back("f_dc_" + std::to_string(i));
  if (!seen_op) missing.push_back("opacity");
  if (!seen_scale[0]) missing.push_back("scale_0");
  const bool isotropic = !seen_scale[1] && !seen_scale[2];
  if (!isotropic)
    for (int i = 1; i < 3; ++i) if (!seen_scale[i]) missing.push_back("scale_" + std::to_string(i));
  for (int i = 0; i < 4; ++i) if (!seen_rot[i]) missing.push_back("rot_" + std::to_string(i));
  const int n_rest = int(rest_idx.size());
  int degree = -1;
  for (int d = 0; d <= 3; ++d)
    if (3 * sh_rest_count(d) == n_rest) degree = d;
  if (degree >= 0) {
    std::vector<uint8_t> have(size_t(n_rest), 0);
    for (int i : rest_idx) if (i < n_rest) have[size_t(i)] = 1;
    for (int i = 0; i < n_rest; ++i) if (!have[size_t(i)]) missing.push_back("f_rest_" + std::to_string(i));
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& s : missing) list += (list.empty() ? "" : ", ") + s;
    fail(name, "missing required vertex properties: " + list);
  }
  if (degree < 0)
    fail(name, "f_rest count " + std::to_string(n_rest) +
                   " does not match an SH degree (0, 9, 24 or 45 f_rest_* properties expected)");

  if (h.format == PlyFormat::binary_little_endian) {
    BinarySource src(bytes, h.body);
    // Fixed-size vertex records after fixed-size leading elements: check the length up front.
    bool fixed = true;
    size_t rec = 0, reserve = 0;
    for (const Property& p : ve.props) { fixed = fixed && !p.is_list; rec += size_t(p.type.size); }
    for (size_t e = 0; e < vertex_el; ++e)
      for (const Property& p : h.elements[e].props) fixed = fixed && !p.is_list;
    if (fixed && rec > 0) {
      uint64_t before = 0;
      for (size_t e = 0; e < vertex_el; ++e) {
        size_t r = 0;
        for (const Property& p : h.elements[e].props) r += size_t(p.type.size);
        before += h.elements[e].count * r;
      }
      const uint64_t avail = bytes.size() - h.body;
      if (before > avail)
        fail(name, "truncated body: the elements before 'vertex' need " + std::to_string(before) +
                       " bytes, only " + std::to_string(avail) + " present");
      if (ve.count > (avail - before) / rec)
        fail(name, "truncated body: expected " + std::to_string(ve.count) + " vertices (" + std::to_string(rec) +
                       " bytes each), only " + std::to_string((avail - before) / rec) + " complete");
      reserve = size_t(ve.count);  // bounded by the file size
    }
    return read_body(src, h, vertex_el, slots, degree, isotropic, reserve, name);
  }
  AsciiSource src(bytes, h.body);
  return read_body(src, h, vertex_el, slots, degree, isotropic, 0, name);
}

GaussianMap<float> read_ply(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open file for reading");
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {  // libstdc++'s filebuf throws on read errors (e.g. a folder)
    fail(path, std::string("read error (") + e.what() + ")");
  }
  if (f.bad()) fail(path, "read error");
  return parse_ply(bytes, path);
}

std::string serialize_ply(const GaussianMap<float>& m, PlyFormat format, const std::string& name) {
  try {
    m.check();
  } catch (const std::invalid_argument& e) {
    fail(name, std::string("cannot write an inconsistent map: ") + e.what());
  }
  if (m.sh_degree < 0 || m.sh_degree > 3) fail(name, "SH degree " + std::to_string(m.sh_degree) + " not in 0..3");
  const int K = sh_rest_count(m.sh_degree);
  const int ns = m.isotropic ? 1 : 3;
  const size_t n = m.size();

  std::vector<std::string> names = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
  for (int i = 0; i < 3 * K; ++i) names.push_back("f_rest_" + std::to_string(i));
  names.push_back("opacity");
  for (int i = 0; i < ns; ++i) names.push_back("scale_" + std::to_string(i));
  for (int i = 0; i < 4; ++i) names.push_back("rot_" + std::to_string(i));

  std::string out = "ply\nformat ";
  out += (format == PlyFormat::ascii ? "ascii" : "binary_little_endian");
  out += " 1.0\nelement vertex " + std::to_string(n) + "\n";
  for (const auto& s : names) out += "property float " + s + "\n";
  out += "end_header\n";

  std::vector<float> rec(names.size());
  char buf[32];
  for (size_t i = 0; i < n; ++i) {
    size_t o = 0;
    for (int k = 0; k < 3; ++k) rec[o++] = m.xyz[3 * i + size_t(k)];
    for (int k = 0; k < 3; ++k) rec[o++] = 0.0f;
    for (int k = 0; k < 3; ++k) rec[o++] = m.f_dc[3 * i + size_t(k)];
    for (int ch = 0; ch < 3; ++ch)
      for (int k = 0; k < K; ++k) rec[o++] = m.f_rest[i * size_t(3 * K) + size_t(k * 3 + ch)];
    rec[o++] = m.opacity[i];
    for (int k = 0; k < ns; ++k) rec[o++] = m.scaling[i * size_t(ns) + size_t(k)];
    for (int k = 0; k < 4; ++k) rec[o++] = m.rotation[4 * i + size_t(k)];
    for (size_t k = 0; k < rec.size(); ++k) {
      if (!std::isfinite(rec[k]))
        fail(name, "cannot write vertex " + std::to_string(i) + " property '" + names[k] + "': not finite");
      if (format == PlyFormat::ascii) {
        std::snprintf(buf, sizeof buf, "%.9g", double(rec[k]));
        out += buf;
        out += (k + 1 == rec.size() ? '\n' : ' ');
      } else {
        put_f32(out, rec[k]);
      }
    }
  }
  return out;
}

void write_ply(const std::string& path, const GaussianMap<float>& map, PlyFormat format) {
  const std::string bytes = serialize_ply(map, format, path);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) fail(path, "cannot open file for writing");
  f.write(bytes.data(), std::streamsize(bytes.size()));
  f.close();
  if (!f) fail(path, "write error");
}

}  // namespace rtgs::golden
