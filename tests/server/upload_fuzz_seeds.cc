// Writes the seeds of upload_fuzz (tests/server/upload_fuzz.cc) into OUT_DIR: real uploads of
// the bundled smoke case framed as that target reads them (flags byte, then 3-byte
// little-endian length + serialized v1::UploadPart per part), cut into chunks as clients send
// them — raw file bytes (gzip geometry, plain mesh, a Nastran deck) and packed MeshDocument
// chunks (entities first, then one block per chunk).
// usage: upload_fuzz_seeds OUT_DIR CASE_DIR NASTRAN_DECK
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/io/msh_reader.h"
#include "proto/convert/smoothing_convert.h"
#include "shellsmooth/v1/service.pb.h"
#include "core/common/input_file.h"

namespace {

namespace v1 = shellsmooth::v1;

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string Frame(bool require_spec, int limit_level, const std::vector<v1::UploadPart>& parts) {
  std::string out(1, static_cast<char>((require_spec ? 1 : 0) | (limit_level << 1)));
  for (const v1::UploadPart& part : parts) {
    const std::string bytes = part.SerializeAsString();
    const size_t n = bytes.size();
    out += static_cast<char>(n & 0xff);
    out += static_cast<char>((n >> 8) & 0xff);
    out += static_cast<char>((n >> 16) & 0xff);
    out += bytes;
  }
  return out;
}

v1::UploadPart Spec() {
  v1::UploadPart part;
  part.mutable_spec()->set_label("seed");
  part.mutable_spec()->mutable_options()->set_iterations(3);
  return part;
}

// Raw file bytes in `pieces` chunks, the format in the first one.
void AddFile(std::vector<v1::UploadPart>* parts, bool geometry, const std::string& bytes,
             v1::FileFormat format, int pieces) {
  const size_t step = (bytes.size() + pieces - 1) / pieces;
  for (size_t at = 0; at < bytes.size(); at += step) {
    v1::UploadPart& part = parts->emplace_back();
    v1::DataChunk* chunk = geometry ? part.mutable_geometry() : part.mutable_mesh();
    chunk->set_file_bytes(bytes.substr(at, step));
    if (at == 0) chunk->set_format(format);
  }
}

// Packed documents: entities first, then one node or element block per chunk.
void AddDocument(std::vector<v1::UploadPart>* parts, bool geometry, const v1::MeshDocument& whole) {
  auto chunk = [&]() -> v1::MeshDocument* {
    v1::UploadPart& part = parts->emplace_back();
    return (geometry ? part.mutable_geometry() : part.mutable_mesh())->mutable_document();
  };
  *chunk()->mutable_entities() = whole.entities();
  for (const v1::NodeBlock& b : whole.node_blocks()) *chunk()->add_node_blocks() = b;
  for (const v1::ElementBlock& b : whole.element_blocks()) *chunk()->add_element_blocks() = b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s OUT_DIR CASE_DIR NASTRAN_DECK\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1], case_dir = argv[2], deck = argv[3];
  const std::string geometry_gz = ReadBytes(case_dir / "geometry.msh.gz");
  const std::string nastran = ReadBytes(deck);
  absl::StatusOr<std::string> mesh = shellsmooth::ReadInputFile(case_dir / "mesh.msh.gz", "mesh");
  auto mesh_doc = mesh.ok() ? shellsmooth::ReadMsh(*mesh, "mesh")
                            : absl::StatusOr<shellsmooth::MshDocument>(mesh.status());
  if (geometry_gz.empty() || nastran.empty() || !mesh_doc.ok()) {
    std::fprintf(stderr, "upload_fuzz_seeds: cannot read the case in %s or %s\n",
                 case_dir.c_str(), deck.c_str());
    return 1;
  }
  std::filesystem::create_directories(out);
  struct Seed {
    const char* name;
    bool require_spec;
    int limit_level;
    std::vector<v1::UploadPart> parts;
  };
  std::vector<Seed> seeds(4);
  seeds[0] = {"raw_gzip_geometry_plain_mesh", true, 3, {Spec()}};
  AddFile(&seeds[0].parts, true, geometry_gz, v1::FILE_FORMAT_MSH, 3);
  AddFile(&seeds[0].parts, false, *mesh, v1::FILE_FORMAT_MSH, 2);
  seeds[1] = {"nastran_mesh", true, 3, {Spec()}};
  AddFile(&seeds[1].parts, true, geometry_gz, v1::FILE_FORMAT_MSH, 1);
  AddFile(&seeds[1].parts, false, nastran, v1::FILE_FORMAT_NASTRAN, 2);
  seeds[2] = {"document_mesh", false, 2, {}};
  AddDocument(&seeds[2].parts, false, shellsmooth::ToProto(*mesh_doc));
  seeds[3] = {"mesh_only_small_limit", false, 0, {}};
  AddFile(&seeds[3].parts, false, *mesh, v1::FILE_FORMAT_MSH, 4);
  for (const Seed& seed : seeds) {
    std::ofstream file(out / (std::string(seed.name) + ".bin"), std::ios::binary);
    file << Frame(seed.require_spec, seed.limit_level, seed.parts);
    if (!file) {
      std::fprintf(stderr, "upload_fuzz_seeds: cannot write %s\n", (out / seed.name).c_str());
      return 1;
    }
  }
  return 0;
}
