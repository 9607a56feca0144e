#include "core/common/atomic_file.h"
#include "core/io/msh_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/io/msh_reader.h"

namespace shellsmooth {
namespace {

absl::Status Invalid(absl::string_view where, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("cannot write MSH: ", where, ": ", what));
}

bool Finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

template <typename Entity>
absl::Status ValidateEntity(const Entity& e, absl::string_view kind,
                            const std::vector<int>& bounding) {
  const std::string where = absl::StrCat(kind, " entity ", e.tag);
  if (e.tag <= 0) return Invalid(where, "entity tag must be positive");
  for (int t : e.physical_tags) {
    if (t == 0) return Invalid(where, "physical tag 0");
  }
  for (int t : bounding) {
    if (t == 0) return Invalid(where, "bounding entity tag 0");
  }
  return absl::OkStatus();
}

template <typename Entity>
absl::Status ValidateBox(const Entity& e, absl::string_view kind) {
  if (!Finite(e.box.min) || !Finite(e.box.max)) {
    return Invalid(absl::StrCat(kind, " entity ", e.tag), "non-finite bounding box");
  }
  return absl::OkStatus();
}

absl::Status Validate(const MshDocument& doc) {
  for (const MshPhysicalName& p : doc.physical_names) {
    if (p.dim < 0 || p.dim > 3 || p.tag == 0) {
      return Invalid(absl::StrCat("physical name '", p.name, "'"), "bad dimension or tag 0");
    }
    if (p.name.find_first_of("\"\n") != std::string::npos) {
      return Invalid(absl::StrCat("physical group (", p.dim, ", ", p.tag, ")"),
                     "name contains a quote or a newline");
    }
  }
  const Topology& t = doc.entities;
  for (const PointEntity& p : t.points) {
    RETURN_IF_ERROR(ValidateEntity(p, "point", {}));
    if (!Finite(p.xyz)) return Invalid(absl::StrCat("point entity ", p.tag), "non-finite xyz");
  }
  for (const CurveEntity& c : t.curves) {
    RETURN_IF_ERROR(ValidateEntity(c, "curve", c.bounding_points));
    RETURN_IF_ERROR(ValidateBox(c, "curve"));
  }
  for (const SurfaceEntity& s : t.surfaces) {
    RETURN_IF_ERROR(ValidateEntity(s, "surface", s.bounding_curves));
    RETURN_IF_ERROR(ValidateBox(s, "surface"));
  }
  for (const VolumeEntity& v : t.volumes) {
    RETURN_IF_ERROR(ValidateEntity(v, "volume", v.bounding_surfaces));
    RETURN_IF_ERROR(ValidateBox(v, "volume"));
  }
  for (size_t b = 0; b < doc.node_blocks.size(); ++b) {
    const MshNodeBlock& block = doc.node_blocks[b];
    const std::string where = absl::StrCat("node block ", b, " (entity dim ", block.entity_dim,
                                           ", tag ", block.entity_tag, ")");
    if (block.entity_dim < 0 || block.entity_dim > 3) return Invalid(where, "dimension not 0..3");
    if (block.entity_tag <= 0) return Invalid(where, "entity tag must be positive");
    if (block.xyz.size() != block.tags.size()) {
      return Invalid(where, absl::StrCat(block.tags.size(), " tags but ", block.xyz.size(),
                                         " coordinates"));
    }
    if (block.parametric) {
      if (block.entity_dim == 3) return Invalid(where, "parametric nodes on a volume");
      if (block.uv.size() != block.tags.size()) {
        return Invalid(where, absl::StrCat(block.tags.size(), " tags but ", block.uv.size(),
                                           " parametric coordinates"));
      }
    }
    for (size_t i = 0; i < block.tags.size(); ++i) {
      if (block.tags[i] <= 0) return Invalid(where, absl::StrCat("node tag ", block.tags[i]));
      if (!Finite(block.xyz[i])) {
        return Invalid(where, absl::StrCat("node ", block.tags[i], " has non-finite xyz"));
      }
      if (block.parametric && !(std::isfinite(block.uv[i].x()) && std::isfinite(block.uv[i].y()))) {
        return Invalid(where, absl::StrCat("node ", block.tags[i], " has non-finite uv"));
      }
    }
  }
  for (size_t b = 0; b < doc.element_blocks.size(); ++b) {
    const MshElementBlock& block = doc.element_blocks[b];
    const std::string where =
        absl::StrCat("element block ", b, " (entity dim ", block.entity_dim, ", tag ",
                     block.entity_tag, ", type ", block.element_type, ")");
    if (block.entity_dim < 0 || block.entity_dim > 3) return Invalid(where, "dimension not 0..3");
    if (block.entity_tag <= 0) return Invalid(where, "entity tag must be positive");
    const int npe = MshNodesPerElement(block.element_type);
    if (npe == 0) return Invalid(where, "unknown element type");
    if (block.nodes_per_element != npe) {
      return Invalid(where, absl::StrCat("nodes_per_element ", block.nodes_per_element,
                                         " but the type has ", npe));
    }
    if (block.node_tags.size() != block.tags.size() * static_cast<size_t>(npe)) {
      return Invalid(where, absl::StrCat(block.tags.size(), " elements but ",
                                         block.node_tags.size(), " node tags"));
    }
    for (int64_t tag : block.tags) {
      if (tag <= 0) return Invalid(where, absl::StrCat("element tag ", tag));
    }
    for (int64_t tag : block.node_tags) {
      if (tag <= 0) return Invalid(where, absl::StrCat("element node tag ", tag));
    }
  }
  for (const MshSurfaceParametrization& p : doc.surface_parametrizations) {
    const std::string where = absl::StrCat("parametrization of surface ", p.surface_tag);
    const size_t n = p.xyz.size();
    if (p.surface_tag <= 0) return Invalid(where, "surface tag must be positive");
    if (p.uv.size() != n) return Invalid(where, "uv and xyz sizes differ");
    if (!p.curvature_max.empty() && p.curvature_max.size() != n) {
      return Invalid(where, "curvature_max and xyz sizes differ");
    }
    if (!p.curvature_min.empty() && p.curvature_min.size() != n) {
      return Invalid(where, "curvature_min and xyz sizes differ");
    }
    for (size_t i = 0; i < n; ++i) {
      if (!Finite(p.xyz[i]) || !std::isfinite(p.uv[i].x()) || !std::isfinite(p.uv[i].y()) ||
          (!p.curvature_max.empty() && !Finite(p.curvature_max[i])) ||
          (!p.curvature_min.empty() && !Finite(p.curvature_min[i]))) {
        return Invalid(where, absl::StrCat("non-finite value at node index ", i));
      }
    }
    for (const auto& tri : p.triangles) {
      for (int32_t k : tri) {
        if (k < 0 || static_cast<size_t>(k) >= n) {
          return Invalid(where, absl::StrCat("triangle node index ", k, " out of range"));
        }
      }
    }
  }
  return absl::OkStatus();
}

// Appends values either as text (separated by spaces, EndLine ends the line) or as raw
// little-endian binary (int = int32, size = uint64, double), the two encodings of MSH 4.1.
class Emitter {
 public:
  explicit Emitter(bool binary) : binary_(binary) {}

  void Text(absl::string_view s) { out_.append(s.data(), s.size()); }
  void Int(int v) {
    if (binary_) return Raw(static_cast<int32_t>(v));
    Number(v);
  }
  void Size(uint64_t v) {
    if (binary_) return Raw(v);
    Number(v);
  }
  void Double(double v) {
    if (binary_) return Raw(v);
    Number(v);
  }
  void Vec(const Vec3& v) {
    Double(v.x());
    Double(v.y());
    Double(v.z());
  }
  void EndLine() {
    if (binary_) return;
    if (!out_.empty() && out_.back() == ' ') out_.back() = '\n';
    else out_.push_back('\n');
  }
  // Opens a section whose data may be binary.
  void Begin(absl::string_view name) { absl::StrAppend(&out_, "$", name, "\n"); }
  void End(absl::string_view name) {
    if (binary_) out_.push_back('\n');
    absl::StrAppend(&out_, "$End", name, "\n");
  }
  std::string Take() { return std::move(out_); }

 private:
  template <typename T>
  void Raw(T v) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    out_.append(bytes, sizeof(T));
  }
  template <typename T>
  void Number(T v) {
    char buf[40];
    auto result = std::to_chars(buf, buf + sizeof(buf), v);
    out_.append(buf, result.ptr);
    out_.push_back(' ');
  }

  bool binary_;
  std::string out_;
};

template <typename Entity>
void EmitBoxed(Emitter& e, const Entity& entity, const std::vector<int>& bounding) {
  e.Int(entity.tag);
  e.Vec(entity.box.min);
  e.Vec(entity.box.max);
  e.Size(entity.physical_tags.size());
  for (int t : entity.physical_tags) e.Int(t);
  e.Size(bounding.size());
  for (int t : bounding) e.Int(t);
  e.EndLine();
}

}  // namespace

absl::StatusOr<std::string> WriteMshToString(const MshDocument& doc,
                                             const MshWriteOptions& options) {
  RETURN_IF_ERROR(Validate(doc));
  Emitter e(options.binary);
  e.Text(options.binary ? "$MeshFormat\n4.1 1 8\n" : "$MeshFormat\n4.1 0 8\n");
  if (options.binary) {
    e.Int(1);
    e.Text("\n");
  }
  e.Text("$EndMeshFormat\n");

  if (!doc.physical_names.empty()) {
    e.Text(absl::StrCat("$PhysicalNames\n", doc.physical_names.size(), "\n"));
    for (const MshPhysicalName& p : doc.physical_names) {
      e.Text(absl::StrCat(p.dim, " ", p.tag, " \"", p.name, "\"\n"));
    }
    e.Text("$EndPhysicalNames\n");
  }

  const Topology& t = doc.entities;
  if (!t.points.empty() || !t.curves.empty() || !t.surfaces.empty() || !t.volumes.empty()) {
    e.Begin("Entities");
    e.Size(t.points.size());
    e.Size(t.curves.size());
    e.Size(t.surfaces.size());
    e.Size(t.volumes.size());
    e.EndLine();
    for (const PointEntity& p : t.points) {
      e.Int(p.tag);
      e.Vec(p.xyz);
      e.Size(p.physical_tags.size());
      for (int tag : p.physical_tags) e.Int(tag);
      e.EndLine();
    }
    for (const CurveEntity& c : t.curves) EmitBoxed(e, c, c.bounding_points);
    for (const SurfaceEntity& s : t.surfaces) EmitBoxed(e, s, s.bounding_curves);
    for (const VolumeEntity& v : t.volumes) EmitBoxed(e, v, v.bounding_surfaces);
    e.End("Entities");
  }

  {
    uint64_t count = 0;
    int64_t min_tag = std::numeric_limits<int64_t>::max(), max_tag = 0;
    for (const MshNodeBlock& b : doc.node_blocks) {
      count += b.tags.size();
      for (int64_t tag : b.tags) {
        min_tag = std::min(min_tag, tag);
        max_tag = std::max(max_tag, tag);
      }
    }
    if (count == 0) min_tag = 0;
    e.Begin("Nodes");
    e.Size(doc.node_blocks.size());
    e.Size(count);
    e.Size(static_cast<uint64_t>(min_tag));
    e.Size(static_cast<uint64_t>(max_tag));
    e.EndLine();
    for (const MshNodeBlock& b : doc.node_blocks) {
      e.Int(b.entity_dim);
      e.Int(b.entity_tag);
      e.Int(b.parametric ? 1 : 0);
      e.Size(b.tags.size());
      e.EndLine();
      for (int64_t tag : b.tags) {
        e.Size(static_cast<uint64_t>(tag));
        e.EndLine();
      }
      const int num_param = b.parametric ? b.entity_dim : 0;
      for (size_t i = 0; i < b.xyz.size(); ++i) {
        e.Vec(b.xyz[i]);
        for (int k = 0; k < num_param; ++k) e.Double(b.uv[i][k]);
        e.EndLine();
      }
    }
    e.End("Nodes");
  }

  {
    uint64_t count = 0;
    int64_t min_tag = std::numeric_limits<int64_t>::max(), max_tag = 0;
    for (const MshElementBlock& b : doc.element_blocks) {
      count += b.tags.size();
      for (int64_t tag : b.tags) {
        min_tag = std::min(min_tag, tag);
        max_tag = std::max(max_tag, tag);
      }
    }
    if (count == 0) min_tag = 0;
    e.Begin("Elements");
    e.Size(doc.element_blocks.size());
    e.Size(count);
    e.Size(static_cast<uint64_t>(min_tag));
    e.Size(static_cast<uint64_t>(max_tag));
    e.EndLine();
    for (const MshElementBlock& b : doc.element_blocks) {
      e.Int(b.entity_dim);
      e.Int(b.entity_tag);
      e.Int(b.element_type);
      e.Size(b.tags.size());
      e.EndLine();
      const size_t npe = static_cast<size_t>(b.nodes_per_element);
      for (size_t i = 0; i < b.tags.size(); ++i) {
        e.Size(static_cast<uint64_t>(b.tags[i]));
        for (size_t k = 0; k < npe; ++k) e.Size(static_cast<uint64_t>(b.node_tags[i * npe + k]));
        e.EndLine();
      }
    }
    e.End("Elements");
  }

  if (!doc.surface_parametrizations.empty()) {
    e.Begin("Parametrizations");
    e.Size(0);
    e.Size(doc.surface_parametrizations.size());
    e.EndLine();
    for (const MshSurfaceParametrization& p : doc.surface_parametrizations) {
      e.Int(p.surface_tag);
      e.EndLine();
      e.Size(p.xyz.size());
      e.Size(p.triangles.size());
      e.EndLine();
      for (size_t i = 0; i < p.xyz.size(); ++i) {
        e.Vec(p.xyz[i]);
        e.Double(p.uv[i].x());
        e.Double(p.uv[i].y());
        e.Vec(p.curvature_max.empty() ? Vec3::Zero() : p.curvature_max[i]);
        e.Vec(p.curvature_min.empty() ? Vec3::Zero() : p.curvature_min[i]);
        e.EndLine();
      }
      for (const auto& tri : p.triangles) {
        e.Int(tri[0]);
        e.Int(tri[1]);
        e.Int(tri[2]);
        e.EndLine();
      }
    }
    e.End("Parametrizations");
  }
  return e.Take();
}

absl::Status WriteMsh(const MshDocument& doc, std::ostream& out, const MshWriteOptions& options) {
  ASSIGN_OR_RETURN(const std::string image, WriteMshToString(doc, options));
  out.write(image.data(), static_cast<std::streamsize>(image.size()));
  out.flush();
  if (!out) return absl::InternalError("cannot write MSH: output stream failed");
  return absl::OkStatus();
}

absl::Status WriteMshFile(const MshDocument& doc, const std::filesystem::path& path,
                          const MshWriteOptions& options) {
  ASSIGN_OR_RETURN(const std::string image, WriteMshToString(doc, options));
  return WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(image.data(), static_cast<std::streamsize>(image.size()));
    return absl::OkStatus();
  });
}

}  // namespace shellsmooth
