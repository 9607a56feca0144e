#include "core/io/vtu_writer.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string_view>
#include <type_traits>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/atomic_file.h"
#include "core/common/status_macros.h"
#include "core/common/xml_escape.h"

namespace shellsmooth {
namespace {

// One DataArray, encoded either as text (kAscii) or raw little-endian bytes (appended).
struct EncodedArray {
  std::string type;  // VTK type name
  std::string name;
  int components = 1;
  std::string payload;
};

template <typename T>
void AppendAscii(std::string& out, T value) {
  char buffer[40];
  std::to_chars_result r;
  if constexpr (std::is_same_v<T, uint8_t> || std::is_same_v<T, int8_t>) {
    r = std::to_chars(buffer, buffer + sizeof(buffer), static_cast<int>(value));
  } else {
    r = std::to_chars(buffer, buffer + sizeof(buffer), value);
  }
  out.append(buffer, r.ptr);
}

template <typename T>
void AppendLittleEndian(std::string& out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

template <typename T>
EncodedArray Encode(std::string type, std::string name, int components,
                    const std::vector<T>& values, VtuEncoding encoding) {
  EncodedArray array{std::move(type), std::move(name), components, {}};
  if (encoding == VtuEncoding::kAscii) {
    array.payload.reserve(values.size() * 8);
    for (size_t i = 0; i < values.size(); ++i) {
      if (i % 12 == 0) {
        array.payload += "\n          ";
      } else {
        array.payload.push_back(' ');
      }
      AppendAscii(array.payload, values[i]);
    }
    array.payload += "\n        ";
  } else {
    const uint64_t bytes = values.size() * sizeof(T);
    array.payload.reserve(sizeof(uint64_t) + bytes);
    AppendLittleEndian(array.payload, bytes);
    for (const T& v : values) AppendLittleEndian(array.payload, v);
  }
  return array;
}

absl::Status CheckInput(const ShellMesh& mesh, std::span<const VtuCellArray> cell_data,
                        VtuEncoding encoding) {
  const size_t n = mesh.xyz.size();
  if (mesh.node_tags.size() != n || mesh.classification.size() != n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "VTU writer: mesh has %d nodes but %d node tags and %d classifications", n,
        mesh.node_tags.size(), mesh.classification.size()));
  }
  const size_t e = mesh.element_nodes.size();
  if (mesh.element_tags.size() != e || mesh.element_face.size() != e) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "VTU writer: mesh has %d elements but %d element tags and %d element faces", e,
        mesh.element_tags.size(), mesh.element_face.size()));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!mesh.xyz[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "VTU writer: node %d (index %d) has a non-finite coordinate", mesh.node_tags[i], i));
    }
  }
  for (size_t k = 0; k < e; ++k) {
    const std::array<int32_t, 4>& nodes = mesh.element_nodes[k];
    for (int c = 0; c < (ShellMesh::IsQuad(nodes) ? 4 : 3); ++c) {
      if (nodes[c] < 0 || static_cast<size_t>(nodes[c]) >= n) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "VTU writer: element %d corner %d references node index %d of %d nodes",
            mesh.element_tags[k], c + 1, nodes[c], n));
      }
    }
  }
  absl::flat_hash_set<std::string> names = {"face_tag", "element_tag"};
  for (const VtuCellArray& array : cell_data) {
    if (array.name.empty()) {
      return absl::InvalidArgumentError("VTU writer: a cell array has an empty name");
    }
    for (char c : array.name) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7f) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "VTU writer: cell array name '%s' has a non-printable character",
            absl::CHexEscape(array.name)));
      }
    }
    if (!names.insert(array.name).second) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "VTU writer: cell array name '%s' is used twice or is reserved (face_tag, "
          "element_tag)",
          array.name));
    }
    if (array.values.size() != e) {
      return absl::InvalidArgumentError(
          absl::StrFormat("VTU writer: cell array '%s' has %d values for %d elements",
                          array.name, array.values.size(), e));
    }
    if (encoding == VtuEncoding::kAscii) {
      for (size_t k = 0; k < e; ++k) {
        if (!std::isfinite(array.values[k])) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "VTU writer: cell array '%s' is not finite at element %d (index %d); VTK cannot "
              "read nan/inf in ASCII, use the binary encoding",
              array.name, mesh.element_tags[k], k));
        }
      }
    }
  }
  return absl::OkStatus();
}

void WriteArrays(std::string& xml, const std::string& indent, std::vector<EncodedArray>& arrays,
                 VtuEncoding encoding, std::string& appended) {
  for (EncodedArray& array : arrays) {
    absl::StrAppend(&xml, indent, "<DataArray type=\"", array.type, "\" Name=\"",
                    XmlEscape(array.name), "\"");
    if (array.components != 1) {
      absl::StrAppend(&xml, " NumberOfComponents=\"", array.components, "\"");
    }
    if (encoding == VtuEncoding::kAscii) {
      absl::StrAppend(&xml, " format=\"ascii\">", array.payload, "</DataArray>\n");
    } else {
      absl::StrAppend(&xml, " format=\"appended\" offset=\"", appended.size(), "\"/>\n");
      appended += array.payload;
    }
    array.payload.clear();
    array.payload.shrink_to_fit();
  }
}

}  // namespace

absl::Status WriteVtu(const ShellMesh& mesh, std::span<const VtuCellArray> cell_data,
                      std::ostream& out, VtuEncoding encoding) {
  RETURN_IF_ERROR(CheckInput(mesh, cell_data, encoding));
  const size_t n = mesh.xyz.size();
  const size_t e = mesh.element_nodes.size();

  std::vector<int32_t> dims(n), entity_tags(n);
  for (size_t i = 0; i < n; ++i) {
    dims[i] = static_cast<int32_t>(mesh.classification[i].dim);
    entity_tags[i] = mesh.classification[i].tag;
  }
  std::vector<EncodedArray> point_arrays;
  point_arrays.push_back(Encode("Int64", "node_tag", 1, mesh.node_tags, encoding));
  point_arrays.push_back(Encode("Int32", "classification_dim", 1, dims, encoding));
  point_arrays.push_back(Encode("Int32", "classification_tag", 1, entity_tags, encoding));

  std::vector<EncodedArray> cell_arrays;
  std::vector<int32_t> faces(mesh.element_face.begin(), mesh.element_face.end());
  cell_arrays.push_back(Encode("Int32", "face_tag", 1, faces, encoding));
  cell_arrays.push_back(Encode("Int64", "element_tag", 1, mesh.element_tags, encoding));
  for (const VtuCellArray& array : cell_data) {
    cell_arrays.push_back(Encode("Float64", array.name, 1, array.values, encoding));
  }

  std::vector<double> points;
  points.reserve(3 * n);
  for (const Vec3& p : mesh.xyz) points.insert(points.end(), {p.x(), p.y(), p.z()});
  std::vector<EncodedArray> point_coords;
  point_coords.push_back(Encode("Float64", "Points", 3, points, encoding));
  points = {};

  std::vector<int64_t> connectivity, offsets;
  std::vector<uint8_t> types;
  connectivity.reserve(4 * e);
  offsets.reserve(e);
  types.reserve(e);
  for (const std::array<int32_t, 4>& nodes : mesh.element_nodes) {
    const bool quad = ShellMesh::IsQuad(nodes);
    for (int c = 0; c < (quad ? 4 : 3); ++c) connectivity.push_back(nodes[c]);
    offsets.push_back(static_cast<int64_t>(connectivity.size()));
    types.push_back(static_cast<uint8_t>(quad ? kVtkQuad : kVtkTriangle));
  }
  std::vector<EncodedArray> cells;
  cells.push_back(Encode("Int64", "connectivity", 1, connectivity, encoding));
  cells.push_back(Encode("Int64", "offsets", 1, offsets, encoding));
  cells.push_back(Encode("UInt8", "types", 1, types, encoding));

  std::string xml;
  std::string appended;
  absl::StrAppend(&xml,
                  "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
                  "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                  "  <UnstructuredGrid>\n",
                  "    <Piece NumberOfPoints=\"", n, "\" NumberOfCells=\"", e, "\">\n",
                  "      <PointData Scalars=\"node_tag\">\n");
  WriteArrays(xml, "        ", point_arrays, encoding, appended);
  absl::StrAppend(&xml, "      </PointData>\n      <CellData Scalars=\"face_tag\">\n");
  WriteArrays(xml, "        ", cell_arrays, encoding, appended);
  absl::StrAppend(&xml, "      </CellData>\n      <Points>\n");
  WriteArrays(xml, "        ", point_coords, encoding, appended);
  absl::StrAppend(&xml, "      </Points>\n      <Cells>\n");
  WriteArrays(xml, "        ", cells, encoding, appended);
  absl::StrAppend(&xml, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n");
  out.write(xml.data(), static_cast<std::streamsize>(xml.size()));
  if (encoding == VtuEncoding::kBinaryAppended) {
    out << "  <AppendedData encoding=\"raw\">\n   _";
    out.write(appended.data(), static_cast<std::streamsize>(appended.size()));
    out << "\n  </AppendedData>\n";
  }
  out << "</VTKFile>\n";
  out.flush();
  if (!out) return absl::DataLossError("VTU writer: the output stream failed");
  return absl::OkStatus();
}

absl::Status WriteVtu(const ShellMesh& mesh, std::span<const VtuCellArray> cell_data,
                      const std::filesystem::path& path, VtuEncoding encoding) {
  RETURN_IF_ERROR(CheckInput(mesh, cell_data, encoding));
  return WriteFileAtomically(
      path, [&](std::ostream& out) { return WriteVtu(mesh, cell_data, out, encoding); });
}

}  // namespace shellsmooth
