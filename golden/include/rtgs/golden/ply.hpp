// Import/export of Gaussian maps in the standard 3DGS PLY layout (map checkpoints, initial maps
// and final reconstructions of the SLAM run; the same layout 3DGS/MonoGS save_ply writes).
#pragma once

#include <stdexcept>
#include <string>

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

/// Any problem reading or writing a PLY file. The message starts with "PLY '<name>': " where
/// name is the file path (or the name given to the in-memory functions).
class PlyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class PlyFormat { binary_little_endian, ascii };

/// Limit on the header size: a file without "end_header" in its first kPlyMaxHeaderBytes bytes
/// is rejected ("header too long").
inline constexpr size_t kPlyMaxHeaderBytes = 65536;

/// Read a 3DGS PLY file (binary_little_endian or ascii 1.0).
/// Vertex properties may come in any order and with any scalar type (char/int8, uchar/uint8,
/// short/int16, ushort/uint16, int/int32, uint/uint32, float/float32, double/float64; values are
/// converted to float). Required: x y z f_dc_0..2 opacity scale_0 [scale_1 scale_2] rot_0..3;
/// f_rest_0..M-1 with M in {0, 9, 24, 45} gives the SH degree 0..3 (file order channel-major,
/// converted to GaussianMap's [k*3 + ch]); only scale_0 → isotropic map. Unknown properties
/// (normals, colours, lists, ...) are skipped. Elements before "vertex" are skipped (fixed-size
/// and list properties), elements and bytes after the vertex records are ignored. Non-finite
/// values of the used properties (also doubles that overflow float) are rejected naming the
/// vertex and property. ASCII bodies are read as a whitespace-separated token stream.
GaussianMap<float> read_ply(const std::string& path);
/// Same from the file contents in memory; `name` is used in error messages.
GaussianMap<float> parse_ply(const std::string& bytes, const std::string& name = "<memory>");

/// Write the standard 3DGS layout: x y z nx ny nz f_dc_0..2 f_rest_0..3K-1 opacity
/// scale_0..2 (scale_0 only if isotropic) rot_0..3, all float, normals 0. Default binary
/// little endian; ascii writes 9 significant digits (exact float round trip).
/// Throws PlyError if the map is inconsistent (array sizes) or holds a non-finite value (a file
/// read_ply would reject).
void write_ply(const std::string& path, const GaussianMap<float>& map,
               PlyFormat format = PlyFormat::binary_little_endian);
/// Same into a string (the file contents).
std::string serialize_ply(const GaussianMap<float>& map, PlyFormat format = PlyFormat::binary_little_endian,
                          const std::string& name = "<memory>");

}  // namespace rtgs::golden
