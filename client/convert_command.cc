#include "client/convert_command.h"

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "client/cli_common.h"
#include "core/io/mesh_files.h"

namespace shellsmooth::cli {
namespace {

struct ConvertOptions {
  std::string input, output, geometry;
  bool vtu_ascii = false;
  bool free_field = false;
};

int RunConvert(const ConvertOptions& options) {
  auto mesh = ReadMeshFile(options.input);
  if (!mesh.ok()) return ReportError(mesh.status());
  std::optional<Brep> geometry;
  if (!options.geometry.empty()) {
    auto brep = ReadGeometryFile(options.geometry);
    if (!brep.ok()) return ReportError(brep.status());
    geometry = std::move(*brep);
  }
  WriteMeshOptions write;
  write.geometry = geometry ? &*geometry : nullptr;
  write.vtu_ascii = options.vtu_ascii;
  write.nastran_free_field = options.free_field;
  if (absl::Status s = WriteMeshFile(*mesh, options.output, write); !s.ok()) {
    return ReportError(s);
  }
  std::cerr << "wrote " << options.output << " (" << mesh->NumNodes() << " nodes, "
            << mesh->NumElements() << " elements)\n";
  return kExitOk;
}

}  // namespace

void AddConvertCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Convert a shell mesh between .msh, .bdf/.nas and .vtu (by extension)");
  cmd->add_option("IN", options->input, "Input mesh (.msh, .bdf, .nas, .dat)")->required();
  cmd->add_option("OUT", options->output, "Output mesh (.msh, .bdf, .nas, .vtu)")->required();
  cmd->add_option("--geometry", options->geometry,
                  "Faceted B-rep (.msh) for the VTU quality cell data (reference normals)");
  cmd->add_flag("--vtu-ascii", options->vtu_ascii, "VTU: ASCII data instead of binary");
  cmd->add_flag("--free-field", options->free_field,
                "Nastran: free-field (comma) cards instead of large field");
  cmd->callback([options, exit_code] { *exit_code = RunConvert(*options); });
}

}  // namespace shellsmooth::cli
