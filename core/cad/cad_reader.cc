#include "core/cad/cad_reader.h"

#include <unistd.h>

#include <BRepBndLib.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Poly_PolygonOnTriangulation.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Vertex.hxx>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/brep/brep_builder.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/brep/msh_document.h"

namespace shellsmooth::cad {
namespace {

// OpenCASCADE's data exchange keeps its unit in a process-wide static: one reader at a time.
std::mutex& ExchangeMutex() {
  static std::mutex mutex;
  return mutex;
}

absl::Status Error(const std::string& name, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(name, ": ", what));
}

// STEP unit names (SI prefix + METRE, or a conversion-based unit) -> the xstep.cascade.unit
// value.
std::string UnitFromStepName(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  struct Entry {
    const char* name;
    const char* unit;
  };
  static constexpr Entry kUnits[] = {
      {"MILLIMETRE", "MM"}, {"MILLIMETER", "MM"}, {"CENTIMETRE", "CM"}, {"CENTIMETER", "CM"},
      {"KILOMETRE", "KM"},  {"KILOMETER", "KM"},  {"MICROMETRE", "UM"}, {"MICROMETER", "UM"},
      {"METRE", "M"},       {"METER", "M"},       {"INCH", "INCH"},     {"FOOT", "FT"},
      {"FEET", "FT"},       {"MILE", "MI"},       {"MIL", "MIL"},       {"MICROINCH", "UIN"},
  };
  for (const Entry& e : kUnits) {
    if (name == e.name) return e.unit;
  }
  return "";
}

// IGES global section unit flag (IGES 5.3 §2.2.4.3 parameter 14) -> xstep.cascade.unit.
std::string UnitFromIgesFlag(int flag) {
  switch (flag) {
    case 1:
      return "INCH";
    case 2:
      return "MM";
    case 4:
      return "FT";
    case 5:
      return "MI";
    case 6:
      return "M";
    case 7:
      return "KM";
    case 8:
      return "MIL";
    case 9:
      return "UM";
    case 10:
      return "CM";
    case 11:
      return "UIN";
    default:
      return "";
  }
}

bool KnownUnit(const std::string& unit) {
  for (const char* u : {"MM", "CM", "M", "KM", "UM", "INCH", "FT", "MI", "MIL", "UIN"}) {
    if (unit == u) return true;
  }
  return false;
}

Vec3 ToVec(const gp_Pnt& p) { return Vec3(p.X(), p.Y(), p.Z()); }

void Grow(BoundingBox& box, const Vec3& p, bool first) {
  if (first) {
    box.min = box.max = p;
  } else {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
}

// The tessellated shape as the image of a Gmsh geometry file.
class Tessellation {
 public:
  Tessellation(const TopoDS_Shape& shape, const std::string& name) : shape_(shape), name_(name) {}

  absl::StatusOr<MshDocument> Build(CadInfo& info) {
    TopExp::MapShapes(shape_, TopAbs_FACE, faces_);
    if (faces_.Extent() == 0) return Error(name_, "the CAD model has no face");
    for (int f = 1; f <= faces_.Extent(); ++f) TopExp::MapShapes(faces_(f), TopAbs_EDGE, edges_);
    for (int e = 1; e <= edges_.Extent(); ++e) {
      TopExp::MapShapes(edges_(e), TopAbs_VERTEX, vertices_);
    }
    TopExp::MapShapesAndAncestors(shape_, TopAbs_EDGE, TopAbs_FACE, edge_faces_);
    info.faces = faces_.Extent();
    info.edges = edges_.Extent();
    info.vertices = vertices_.Extent();
    block_of_point_.clear();
    // Vertices.
    for (int v = 1; v <= vertices_.Extent(); ++v) {
      PointEntity p;
      p.tag = v;
      p.xyz = ToVec(BRep_Tool::Pnt(TopoDS::Vertex(vertices_(v))));
      doc_.entities.points.push_back(p);
      vertex_point_.push_back(NewPoint(p.xyz, 0, v));
    }
    // Edges: one discretisation each, taken from the first face that has it.
    edge_polyline_.resize(edges_.Extent() + 1);
    for (int e = 1; e <= edges_.Extent(); ++e) RETURN_IF_ERROR(BuildEdge(e));
    for (int f = 1; f <= faces_.Extent(); ++f) RETURN_IF_ERROR(BuildFace(f));
    // Node blocks per entity, element blocks.
    for (auto& [key, block] : blocks_) doc_.node_blocks.push_back(std::move(block));
    int64_t element_tag = 0;
    for (int v = 1; v <= vertices_.Extent(); ++v) {
      MshElementBlock b;
      b.entity_dim = 0;
      b.entity_tag = v;
      b.element_type = 15;
      b.nodes_per_element = 1;
      b.tags.push_back(++element_tag);
      b.node_tags.push_back(vertex_point_[v - 1] + 1);
      doc_.element_blocks.push_back(std::move(b));
    }
    for (int e = 1; e <= edges_.Extent(); ++e) {
      const std::vector<int32_t>& line = edge_polyline_[e];
      if (line.size() < 2) continue;
      MshElementBlock b;
      b.entity_dim = 1;
      b.entity_tag = e;
      b.element_type = 1;
      b.nodes_per_element = 2;
      for (size_t i = 1; i < line.size(); ++i) {
        b.tags.push_back(++element_tag);
        b.node_tags.push_back(line[i - 1] + 1);
        b.node_tags.push_back(line[i] + 1);
      }
      doc_.element_blocks.push_back(std::move(b));
    }
    for (size_t f = 0; f < face_triangles_.size(); ++f) {
      MshElementBlock b;
      b.entity_dim = 2;
      b.entity_tag = static_cast<int>(f + 1);
      b.element_type = 2;
      b.nodes_per_element = 3;
      for (const auto& t : face_triangles_[f]) {
        b.tags.push_back(++element_tag);
        for (int32_t p : t) b.node_tags.push_back(p + 1);
      }
      doc_.element_blocks.push_back(std::move(b));
    }
    return std::move(doc_);
  }

 private:
  int32_t NewPoint(const Vec3& xyz, int dim, int tag) {
    const int32_t index = static_cast<int32_t>(points_.size());
    points_.push_back(xyz);
    MshNodeBlock& block = blocks_[{dim, tag}];
    block.entity_dim = dim;
    block.entity_tag = tag;
    block.tags.push_back(index + 1);
    block.xyz.push_back(xyz);
    return index;
  }

  // Polygon of `edge` (oriented as in `face`) on the face's triangulation, with its location.
  static Handle(Poly_PolygonOnTriangulation)
      Polygon(const TopoDS_Edge& edge, const TopoDS_Face& face,
              Handle(Poly_Triangulation) & triangulation, TopLoc_Location& location) {
    triangulation = BRep_Tool::Triangulation(face, location);
    if (triangulation.IsNull()) return {};
    return BRep_Tool::PolygonOnTriangulation(edge, triangulation, location);
  }

  absl::Status BuildEdge(int e) {
    const TopoDS_Edge edge = TopoDS::Edge(edges_(e));
    TopoDS_Vertex first, last;
    TopExp::Vertices(edge, first, last, /*CumOri=*/false);
    const int v1 = first.IsNull() ? 0 : vertices_.FindIndex(first);
    const int v2 = last.IsNull() ? 0 : vertices_.FindIndex(last);
    CurveEntity curve;
    curve.tag = e;
    if (v1 > 0) curve.bounding_points.push_back(v1);
    if (v2 > 0) curve.bounding_points.push_back(-v2);
    std::vector<int32_t>& line = edge_polyline_[e];
    if (!BRep_Tool::Degenerated(edge)) {
      const TopTools_ListOfShape& faces = edge_faces_.FindFromKey(edge);
      Handle(Poly_PolygonOnTriangulation) polygon;
      Handle(Poly_Triangulation) triangulation;
      TopLoc_Location location;
      for (const TopoDS_Shape& face : faces) {
        polygon = Polygon(edge, TopoDS::Face(face), triangulation, location);
        if (!polygon.IsNull()) break;
      }
      if (polygon.IsNull()) {
        return Error(name_, absl::StrFormat("edge %d has no discretisation on its faces", e));
      }
      const TColStd_Array1OfInteger& nodes = polygon->Nodes();
      const gp_Trsf trsf = location.Transformation();
      const int n = nodes.Length();
      for (int i = 0; i < n; ++i) {
        const Vec3 p = ToVec(triangulation->Node(nodes(nodes.Lower() + i)).Transformed(trsf));
        if (i == 0 && v1 > 0) {
          line.push_back(vertex_point_[v1 - 1]);
        } else if (i == n - 1 && v2 > 0) {
          line.push_back(vertex_point_[v2 - 1]);
        } else {
          line.push_back(NewPoint(p, 1, e));
        }
      }
      for (size_t i = 0; i < line.size(); ++i) Grow(curve.box, points_[line[i]], i == 0);
    } else if (v1 > 0) {
      curve.box.min = curve.box.max = points_[vertex_point_[v1 - 1]];
    }
    doc_.entities.curves.push_back(std::move(curve));
    return absl::OkStatus();
  }

  absl::Status BuildFace(int f) {
    const TopoDS_Face face = TopoDS::Face(faces_(f));
    TopLoc_Location location;
    const Handle(Poly_Triangulation) triangulation = BRep_Tool::Triangulation(face, location);
    if (triangulation.IsNull() || triangulation->NbTriangles() == 0) {
      return Error(name_, absl::StrFormat("face %d could not be triangulated", f));
    }
    const gp_Trsf trsf = location.Transformation();
    std::vector<int32_t> global(triangulation->NbNodes() + 1, -1);
    SurfaceEntity surface;
    surface.tag = f;
    double tolerance = BRep_Tool::Tolerance(face);
    for (TopExp_Explorer it(face, TopAbs_EDGE); it.More(); it.Next()) {
      const TopoDS_Edge edge = TopoDS::Edge(it.Current());
      const int e = edges_.FindIndex(edge);
      const TopAbs_Orientation orientation = edge.Orientation();
      if (orientation == TopAbs_FORWARD || orientation == TopAbs_REVERSED) {
        surface.bounding_curves.push_back(orientation == TopAbs_FORWARD ? e : -e);
      }
      const Handle(Poly_PolygonOnTriangulation) polygon =
          BRep_Tool::PolygonOnTriangulation(edge, triangulation, location);
      if (polygon.IsNull()) continue;
      const TColStd_Array1OfInteger& nodes = polygon->Nodes();
      const std::vector<int32_t>& line = edge_polyline_[e];
      const bool degenerated = BRep_Tool::Degenerated(edge);
      if (!degenerated && static_cast<int>(line.size()) != nodes.Length()) {
        return Error(name_,
                     absl::StrFormat("edge %d is discretised with %d points on face %d but %d on "
                                     "another face",
                                     e, nodes.Length(), f, line.size()));
      }
      const double edge_tolerance = std::max(tolerance, BRep_Tool::Tolerance(edge));
      for (int i = 0; i < nodes.Length(); ++i) {
        const int node = nodes(nodes.Lower() + i);
        int32_t point;
        if (degenerated) {
          TopoDS_Vertex v = TopExp::FirstVertex(edge);
          point = vertex_point_[vertices_.FindIndex(v) - 1];
        } else {
          point = line[i];
        }
        const Vec3 p = ToVec(triangulation->Node(node).Transformed(trsf));
        if ((p - points_[point]).norm() > 10.0 * edge_tolerance + 1e-9 * diagonal_) {
          return Error(name_,
                       absl::StrFormat("edge %d does not conform on face %d: its point %d lies %g "
                                       "from the shared discretisation",
                                       e, f, i, (p - points_[point]).norm()));
        }
        global[node] = point;
      }
    }
    for (int i = 1; i <= triangulation->NbNodes(); ++i) {
      if (global[i] < 0)
        global[i] = NewPoint(ToVec(triangulation->Node(i).Transformed(trsf)), 2, f);
    }
    const bool reversed = face.Orientation() == TopAbs_REVERSED;
    std::vector<std::array<int32_t, 3>> triangles;
    triangles.reserve(triangulation->NbTriangles());
    bool first = true;
    for (int t = 1; t <= triangulation->NbTriangles(); ++t) {
      int a, b, c;
      triangulation->Triangle(t).Get(a, b, c);
      if (reversed) std::swap(b, c);
      const std::array<int32_t, 3> tri{global[a], global[b], global[c]};
      // Collapsed at a pole (two corners on the same vertex point): no facet.
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
      triangles.push_back(tri);
      for (int32_t p : tri) {
        Grow(surface.box, points_[p], first);
        first = false;
      }
    }
    face_triangles_.push_back(std::move(triangles));
    doc_.entities.surfaces.push_back(std::move(surface));
    return absl::OkStatus();
  }

 public:
  double diagonal_ = 0.0;

 private:
  const TopoDS_Shape& shape_;
  std::string name_;
  TopTools_IndexedMapOfShape faces_, edges_, vertices_;
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces_;
  MshDocument doc_;
  std::vector<Vec3> points_;
  std::map<std::pair<int, int>, MshNodeBlock> blocks_;
  std::vector<int32_t> block_of_point_;
  std::vector<int32_t> vertex_point_;
  std::vector<std::vector<int32_t>> edge_polyline_;
  std::vector<std::vector<std::array<int32_t, 3>>> face_triangles_;
};

// A private temporary file holding `content` (IGES is read from files only): created by mkstemps
// (mode 0600) in the temporary directory ($TMPDIR, else /tmp), removed on destruction; path()
// is empty when it could not be created or written.
class TempFile {
 public:
  explicit TempFile(const std::string& content, const std::string& suffix) {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    std::string name = (dir / "shellsmooth_cad_XXXXXX").string() + suffix;
    const int fd = mkstemps(name.data(), static_cast<int>(suffix.size()));
    if (fd < 0) return;
    path_ = name;
    size_t written = 0;
    while (written < content.size()) {
      const ssize_t n = write(fd, content.data() + written, content.size() - written);
      if (n <= 0) break;
      written += static_cast<size_t>(n);
    }
    if (close(fd) != 0 || written != content.size()) {
      std::remove(path_.c_str());
      path_.clear();
    }
  }
  ~TempFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

absl::StatusOr<TopoDS_Shape> ReadShape(const std::string& content, const std::string& name,
                                       CadFormat format, const CadOptions& options, CadInfo& info) {
  if (!options.unit.empty() && !KnownUnit(options.unit)) {
    return Error(name, absl::StrCat("unknown length unit '", options.unit,
                                    "' (MM CM M KM UM INCH FT MI MIL UIN)"));
  }
  switch (format) {
    case CadFormat::kBrep: {
      std::istringstream in(content);
      TopoDS_Shape shape;
      BRep_Builder builder;
      BRepTools::Read(shape, in, builder);
      if (shape.IsNull()) return Error(name, "not a readable OpenCASCADE BREP file");
      info.unit = options.unit;
      return shape;
    }
    case CadFormat::kStep: {
      STEPControl_Reader reader;
      std::istringstream in(content);
      if (reader.ReadStream(name.c_str(), in) != IFSelect_RetDone) {
        return Error(name, "not a readable STEP file");
      }
      TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
      reader.FileUnits(lengths, angles, solid_angles);
      info.file_unit = lengths.IsEmpty() ? "" : lengths.First().ToCString();
      std::string unit = options.unit.empty() ? UnitFromStepName(info.file_unit) : options.unit;
      if (unit.empty()) unit = "MM";  // OpenCASCADE's own default
      info.unit = unit;
      Interface_Static::SetCVal("xstep.cascade.unit", unit.c_str());
      reader.TransferRoots();
      TopoDS_Shape shape = reader.OneShape();
      if (shape.IsNull()) return Error(name, "the STEP file holds no shape");
      return shape;
    }
    case CadFormat::kIges: {
      TempFile file(content, ".igs");
      if (file.path().empty()) {
        return absl::InternalError(
            absl::StrCat(name, ": cannot write the IGES data to a temporary file"));
      }
      IGESControl_Reader reader;
      if (reader.ReadFile(file.path().c_str()) != IFSelect_RetDone) {
        return Error(name, "not a readable IGES file");
      }
      const int flag = reader.IGESModel()->GlobalSection().UnitFlag();
      info.file_unit = absl::StrCat(flag, " (", UnitFromIgesFlag(flag), ")");
      std::string unit = options.unit.empty() ? UnitFromIgesFlag(flag) : options.unit;
      if (unit.empty()) unit = "MM";
      info.unit = unit;
      Interface_Static::SetCVal("xstep.cascade.unit", unit.c_str());
      reader.TransferRoots();
      TopoDS_Shape shape = reader.OneShape();
      if (shape.IsNull()) return Error(name, "the IGES file holds no shape");
      return shape;
    }
  }
  return absl::InternalError("unknown CAD format");
}

}  // namespace

absl::StatusOr<Brep> ReadCad(const std::string& content, const std::string& name, CadFormat format,
                             const CadOptions& options, CadInfo* info) {
  CadInfo local;
  CadInfo& out = info != nullptr ? *info : local;
  out = CadInfo();
  std::lock_guard<std::mutex> lock(ExchangeMutex());
  // OpenCASCADE reports through its messenger on stdout; the errors we return say what failed.
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_Printer));
  try {
    ASSIGN_OR_RETURN(TopoDS_Shape shape, ReadShape(content, name, format, options, out));
    // The box of the geometry itself, not enlarged by the shape's tolerances (which do not scale
    // with the unit).
    Bnd_Box box;
    BRepBndLib::AddOptimal(shape, box, /*useTriangulation=*/false, /*useShapeTolerance=*/false);
    if (box.IsVoid()) return Error(name, "the CAD model is empty");
    out.diagonal = std::sqrt(box.SquareExtent());
    out.deflection =
        options.deflection > 0.0 ? options.deflection : kDefaultRelativeDeflection * out.diagonal;
    BRepMesh_IncrementalMesh mesher(shape, out.deflection, /*isRelative=*/false,
                                    options.angular_deflection, /*isInParallel=*/false);
    if (!mesher.IsDone()) return Error(name, "the CAD model could not be triangulated");
    Tessellation tessellation(shape, name);
    tessellation.diagonal_ = out.diagonal;
    ASSIGN_OR_RETURN(MshDocument doc, tessellation.Build(out));
    ASSIGN_OR_RETURN(Brep brep, BuildBrep(doc, name));
    brep.chordal_deflection = out.deflection;
    brep.cad_diagonal = out.diagonal;
    return brep;
  } catch (const Standard_Failure& failure) {
    return Error(name, absl::StrCat("OpenCASCADE failed: ", failure.GetMessageString()));
  }
}

absl::StatusOr<Brep> ReadCadFile(const std::filesystem::path& path, const CadOptions& options,
                                 CadInfo* info) {
  std::optional<CadFormat> format = CadFormatFromPath(path);
  if (!format.has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(),
                     ": not a CAD file (expected .step, .stp, .iges, .igs, .brep or .brp, "
                     "optionally followed by .gz)"));
  }
  ASSIGN_OR_RETURN(std::string content, ReadInputFile(path, "CAD file"));
  return ReadCad(content, path.string(), *format, options, info);
}

}  // namespace shellsmooth::cad
