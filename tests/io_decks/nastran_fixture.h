// A Nastran deck built from a bundled case (see deck_fixtures.h).
#pragma once

#include "tests/io_decks/deck_fixtures.h"

namespace shellsmooth::testing {

struct NastranDeckOptions {
  bool include = true;      // split the deck over INCLUDE files (one nested, one in case control)
  bool cylindrical = true;  // write some GRIDs in a CORD2C system (CP = 5)
  bool tabs = true;         // some small-field GRIDs written with tabs
  bool large_elements = true;  // some shells in large field (meshio reads only small / free)
};

inline BuiltDeck BuildNastranDeck(const ShellMesh& mesh, const NastranDeckOptions& options = {}) {
  BuiltDeck out;
  out.main_name = "deck.bdf";
  const Extras x = MakeExtras(mesh);
  std::ostringstream head, grids[3], elements, extras;
  head << "$ shellsmooth test deck (built from a bundled case)\n"
       << "ID TEST,DECK\nSOL 101\nTIME 10\nCEND\nTITLE = DECK ROUND TRIP\n";
  if (options.include) {
    head << "INCLUDE 'case.inc'\n";
    out.files["case.inc"] = "$ output requests\nDISPLACEMENT(PLOT) = ALL\n";
  }
  head << "SUBCASE 1\n  SPC = 1\n  LOAD = 2\n$\nBEGIN BULK\n"
       << "$-------1-------2-------3-------4-------5-------6-------7-------8-------9-------10\n"
       << "PARAM,POST,-1\n";
  // The cylindrical system: axis along basic z through the origin.
  if (options.cylindrical) {
    head << "CORD2C  5       0       0.      0.      0.      0.      0.      1.      +CS5\n"
         << "+CS5    1.      0.      0.\n";
  }
  std::set<int> faces(mesh.element_face.begin(), mesh.element_face.end());
  for (int face : faces) {
    head << F("PSHELL") << F(I(face)) << F("1") << F("1.0") << "\n";
  }
  head << "MAT1    1       210000.         0.3\n";
  const int32_t n = mesh.NumNodes();
  const int64_t ps_node = mesh.node_tags[n / 2];
  for (int32_t i = 0; i < n; ++i) {
    std::ostringstream& g = grids[options.include ? (3 * i) / n : 0];
    const int64_t id = mesh.node_tags[i];
    const Vec3& p = mesh.xyz[i];
    out.shell_node_ids.push_back(id);
    if (id == ps_node) {
      g << F("GRID") << F(I(id)) << F("") << F(Num(p.x(), 8)) << F(Num(p.y(), 8))
        << F(Num(p.z(), 8)) << F("") << F("123") << "\n";
      out.connection[id].insert("GRID PS");
      continue;
    }
    switch (i % 4) {
      case 0:
        if (options.tabs && i % 8 == 0) {
          g << "GRID\t" << id << "\t\t" << Num(p.x(), 7) << "\t" << Num(p.y(), 7) << "\t"
            << Num(p.z(), 7) << "\n";
        } else {
          g << F("GRID") << F(I(id)) << F("") << F(Num(p.x(), 8)) << F(Num(p.y(), 8))
            << F(Num(p.z(), 8)) << "\n";
        }
        break;
      case 1: {
        const std::string marker = "*G" + I(i % 100000);
        g << F("GRID*") << R(I(id), 16) << R("", 16) << R(Num(p.x(), 16), 16)
          << R(Num(p.y(), 16), 16) << marker << "\n"
          << F(marker) << R(Num(p.z(), 16), 16) << "\n";
        break;
      }
      case 2:
        g << "GRID," << id << ",," << Num(p.x(), 0) << ", " << Num(p.y(), 0) << "," << Num(p.z(), 0)
          << "\n";
        break;
      default:
        if (options.cylindrical) {
          const double r = std::hypot(p.x(), p.y());
          const double theta = std::atan2(p.y(), p.x()) * 180.0 / std::numbers::pi;
          g << F("GRID") << R(I(id), 8) << R("5", 8) << R(Num(r, 8), 8) << R(Num(theta, 8), 8)
            << R(Num(p.z(), 8), 8) << "\n";
        } else {
          g << F("GRID") << R(I(id), 8) << R("", 8) << R(Num(p.x(), 8), 8) << R(Num(p.y(), 8), 8)
            << R(Num(p.z(), 8), 8) << "\n";
        }
        break;
    }
  }
  elements << "$ shell elements\n";
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const bool quad = mesh.IsQuad(e);
    const std::string name = quad ? "CQUAD4" : "CTRIA3";
    const int64_t eid = mesh.element_tags[e];
    const int pid = mesh.element_face[e];
    std::vector<std::string> g;
    for (int k = 0; k < mesh.NumCorners(e); ++k)
      g.push_back(I(mesh.node_tags[mesh.element_nodes[e][k]]));
    ++out.shells;
    switch (e % 4 == 2 && !options.large_elements ? 0 : e % 4) {
      case 0: {
        elements << F(name) << F(I(eid)) << F(I(pid));
        for (const std::string& s : g) elements << F(s);
        elements << "\n";
        break;
      }
      case 1: {
        if (!options.large_elements) {
          // Peers take every field after the PID as a node: a continuation line without data.
          const std::string marker = "+E" + I(e % 100000);
          std::string line = F(name) + F(I(eid)) + F(I(pid));
          for (const std::string& s : g) line += F(s);
          elements << F(line, 72) << marker << "\n" << marker << "\n";
          break;
        }
        // Explicit continuation markers (or a blank field 1 every other time).
        std::string line = F(name) + F(I(eid)) + F(I(pid));
        for (const std::string& s : g) line += F(s);
        line += F("0.0");  // THETA
        if (!quad) line += F("");
        line += F("");  // ZOFFS
        const std::string marker = (e % 8 == 1) ? "+E" + I(e % 100000) : "";
        line = F(line, 72) + marker;
        while (!line.empty() && line.back() == ' ') line.pop_back();
        elements << line << "\n$ thicknesses\n"
                 << F(marker) << F("") << F("") << F("1.0") << F("1.0") << F("1.0")
                 << (quad ? F("1.0") : "") << "\n";
        break;
      }
      case 2: {
        elements << F(name + "*") << R(I(eid), 16) << R(I(pid), 16) << R(g[0], 16) << R(g[1], 16)
                 << "*\n"
                 << F("*") << R(g[2], 16) << (quad ? R(g[3], 16) : "") << "\n";
        break;
      }
      default: {
        elements << name << "," << eid << "," << pid;
        for (const std::string& s : g) elements << "," << s;
        elements << "\n";
        break;
      }
    }
  }
  // Analysis extras.
  extras << "$ constraints on a free edge\n";
  {
    std::string line = F("SPC1") + F("1") + F("123456");
    int field = 3;
    for (int64_t id : x.spc_nodes) {
      if (field == 9) {
        elements.flush();
        extras << line << "\n";
        line = F("+");
        field = 1;
      }
      line += F(I(id));
      ++field;
      out.connection[id].insert("SPC1");
    }
    extras << line << "\n";
  }
  // A THRU range over existing ids.
  std::vector<int64_t> sorted(mesh.node_tags.begin(), mesh.node_tags.end());
  std::sort(sorted.begin(), sorted.end());
  const int64_t lo = sorted[sorted.size() / 3], hi = lo + 3;
  extras << "SPC1,1,3," << lo << ",THRU," << hi << "\n";
  for (int64_t id : sorted) {
    if (id >= lo && id <= hi) out.connection[id].insert("SPC1");
  }
  extras << "$ rigid spiders, a bush between two of them, masses, loads\n";
  for (size_t s = 0; s < x.centers.size(); ++s) {
    extras << F("GRID") << F(I(x.centers[s])) << F("") << F(Num(x.center_xyz[s].x(), 8))
           << F(Num(x.center_xyz[s].y(), 8)) << F(Num(x.center_xyz[s].z(), 8)) << "\n";
    extras << F("RBE2") << F(I(900 + s)) << F(I(x.centers[s])) << F("123456");
    for (int64_t leg : x.spiders[s]) {
      extras << F(I(leg));
      out.connection[leg].insert("RBE2");
    }
    extras << "\n";
    out.connection[x.centers[s]].insert("RBE2");
  }
  extras << "PBUSH   7       K       1.+5    1.+5    1.+5    1.+3    1.+3    1.+3\n"
         << F("CBUSH") << F("950") << F("7") << F(I(x.centers[0])) << F(I(x.centers[1])) << F("")
         << F("") << F("") << F("0") << "\n";
  out.connection[x.centers[0]].insert("CBUSH");
  out.connection[x.centers[1]].insert("CBUSH");
  extras << F("CONM2") << F("960") << F(I(x.centers[2])) << F("0") << F("1.5") << "\n"
         << "CONM2,961," << x.mass_node << ",0,0.1\n";
  out.connection[x.centers[2]].insert("CONM2");
  out.connection[x.mass_node].insert("CONM2");
  extras << F("FORCE") << F("2") << F(I(x.force_node)) << F("0") << F("1.0") << F("0.0") << F("0.0")
         << F("1.0") << "\n";
  out.connection[x.force_node].insert("FORCE");
  extras << F("MOMENT*") << R("2", 16) << R(I(x.centers[1]), 16) << R("0", 16) << R("1.0", 16)
         << "*M1\n"
         << F("*M1") << R("1.0", 16) << R("0.0", 16) << "\n";
  out.connection[x.centers[1]].insert("MOMENT");
  extras << F("RBE3") << F("970") << F("") << F(I(x.centers[2])) << F("123456") << F("1.0")
         << F("123");
  for (size_t k = 0; k < x.rbe3_nodes.size(); ++k) {
    if (k == 2) extras << "\n" << F("+");
    extras << F(I(x.rbe3_nodes[k]));
    out.connection[x.rbe3_nodes[k]].insert("RBE3");
  }
  extras << "\n";
  out.connection[x.centers[2]].insert("RBE3");
  extras << "FOOBAR  1       2       3       $ a card no reader knows\n"
         << "+       4       5\n"
         << "        \n";  // blank line
  // Assemble: main = head, grids[0], extras, INCLUDE (grids[1] + nested INCLUDE of the
  // elements), grids[2], ENDDATA.
  std::string main = head.str() + grids[0].str() + extras.str();
  if (options.include) {
    main += "INCLUDE 'inc/grids.bdf'\n";
    out.files["inc/grids.bdf"] =
        "$ second third of the grids\n" + grids[1].str() + "INCLUDE 'elements.bdf'\n";
    out.files["inc/elements.bdf"] = elements.str();
    main += grids[2].str();
  } else {
    main += elements.str();
  }
  main += "ENDDATA\nanything after ENDDATA is kept as it is\n";
  out.files[out.main_name] = main;
  return out;
}

// Writes the files of `deck` under `dir`; returns the main file's path.
inline std::filesystem::path WriteBuiltDeck(const BuiltDeck& deck,
                                            const std::filesystem::path& dir) {
  for (const auto& [name, content] : deck.files) {
    const std::filesystem::path path = dir / name;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << content;
  }
  return dir / deck.main_name;
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// A fresh folder under the test's temporary directory.
inline std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("shellsmooth_decks_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace shellsmooth::testing
