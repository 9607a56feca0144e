// LS-DYNA and Abaqus decks built from a bundled case (see deck_fixtures.h): the same mesh and
// extras as the Nastran deck, in each format's own keywords.
#pragma once

#include "tests/io_decks/nastran_fixture.h"

namespace shellsmooth::testing {

struct OtherDeckOptions {
  bool include = true;
  bool peer_friendly = false;  // meshio: one *NODE block, shell element types only
};

// LS-DYNA fixed fields: an integer right-justified in `width` columns.
inline std::string Ri(int64_t v, int width) { return R(I(v), width); }

inline BuiltDeck BuildLsDynaDeck(const ShellMesh& mesh, const OtherDeckOptions& options = {}) {
  BuiltDeck out;
  out.main_name = "deck.k";
  const Extras x = MakeExtras(mesh);
  std::ostringstream main, inc;
  main << "*KEYWORD\n$ shellsmooth test deck (built from a bundled case)\n*TITLE\n"
       << "deck round trip, with a comma\n";
  std::set<int> faces(mesh.element_face.begin(), mesh.element_face.end());
  for (int face : faces) {
    main << "*PART\npart " << face << "\n$#     pid     secid       mid\n"
         << Ri(face, 10) << Ri(1, 10) << Ri(1, 10) << "\n";
  }
  main << "*SECTION_SHELL\n         1         2\n       1.0       1.0       1.0       1.0\n"
       << "*MAT_ELASTIC\n         1     7.8-9   210000.       0.3\n";
  const int32_t n = mesh.NumNodes();
  // Four node blocks in the four formats; the third goes to the included file.
  std::ostringstream blocks[4];
  blocks[0] << "*NODE\n$#   nid               x               y               z      tc      rc\n";
  blocks[1] << "*NODE %\n";
  blocks[2] << "*NODE +\n";
  blocks[3] << "*NODE\n";
  for (int32_t i = 0; i < n; ++i) {
    const int64_t id = mesh.node_tags[i];
    const Vec3& p = mesh.xyz[i];
    out.shell_node_ids.push_back(id);
    const int form = i % 4;
    std::ostringstream& b = blocks[form];
    switch (form) {
      case 0:
        b << Ri(id, 8) << R(FNum(p.x(), 16), 16) << R(FNum(p.y(), 16), 16) << R(FNum(p.z(), 16), 16)
          << Ri(0, 8) << Ri(0, 8) << "\n";
        break;
      case 1:
        b << Ri(id, 10) << R(FNum(p.x(), 16), 16) << R(FNum(p.y(), 16), 16)
          << R(FNum(p.z(), 16), 16) << Ri(0, 10) << Ri(0, 10) << "\n";
        break;
      case 2:
        b << Ri(id, 20) << R(FNum(p.x(), 20), 20) << R(FNum(p.y(), 20), 20)
          << R(FNum(p.z(), 20), 20) << "\n";
        break;
      default:
        b << id << "," << FNum(p.x(), 0) << ", " << FNum(p.y(), 0) << "," << FNum(p.z(), 0) << "\n";
        break;
    }
  }
  main << blocks[0].str() << blocks[1].str();
  if (options.include) {
    main << "*INCLUDE\nnodes/more_nodes.k\n";
    out.files["nodes/more_nodes.k"] = "$ included nodes\n" + blocks[2].str();
  } else {
    main << blocks[2].str();
  }
  main << blocks[3].str();
  std::ostringstream shells, thick, comma;
  shells << "*ELEMENT_SHELL\n$#   eid     pid      n1      n2      n3      n4\n";
  thick << "*ELEMENT_SHELL_THICKNESS\n";
  comma << "*ELEMENT_SHELL\n";
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    std::vector<int64_t> g;
    for (int k = 0; k < mesh.NumCorners(e); ++k)
      g.push_back(mesh.node_tags[mesh.element_nodes[e][k]]);
    if (g.size() == 3) g.push_back(g[2]);
    ++out.shells;
    const int64_t eid = mesh.element_tags[e];
    const int pid = mesh.element_face[e];
    switch (e % 3) {
      case 0:
        shells << Ri(eid, 8) << Ri(pid, 8);
        for (int64_t v : g) shells << Ri(v, 8);
        shells << "\n";
        break;
      case 1:
        thick << Ri(eid, 8) << Ri(pid, 8);
        for (int64_t v : g) thick << Ri(v, 8);
        thick << "\n" << R("1.0", 16) << R("1.0", 16) << R("1.0", 16) << R("1.0", 16) << "\n";
        break;
      default:
        comma << eid << "," << pid;
        for (int64_t v : g) comma << "," << v;
        comma << "\n";
        break;
    }
  }
  main << shells.str() << thick.str() << comma.str();
  // Extras: spider centres, node sets, constraints, springs, masses, loads.
  main << "*NODE\n";
  for (size_t s = 0; s < x.centers.size(); ++s) {
    main << Ri(x.centers[s], 8) << R(FNum(x.center_xyz[s].x(), 16), 16)
         << R(FNum(x.center_xyz[s].y(), 16), 16) << R(FNum(x.center_xyz[s].z(), 16), 16) << "\n";
  }
  main << "*SET_NODE_LIST_TITLE\nfree edge\n" << Ri(1, 10) << "\n";
  for (size_t i = 0; i < x.spc_nodes.size(); ++i) {
    main << Ri(x.spc_nodes[i], 10) << ((i % 8 == 7 || i + 1 == x.spc_nodes.size()) ? "\n" : "");
    out.connection[x.spc_nodes[i]].insert("*SET_NODE_LIST_TITLE");
  }
  main << "*BOUNDARY_SPC_SET\n"
       << Ri(1, 10) << Ri(0, 10) << Ri(1, 10) << Ri(1, 10) << Ri(1, 10) << Ri(1, 10) << Ri(1, 10)
       << Ri(1, 10) << "\n";
  for (size_t s = 0; s < x.centers.size(); ++s) {
    main << "*SET_NODE_LIST\n" << Ri(10 + s, 10) << "\n" << Ri(x.centers[s], 10);
    out.connection[x.centers[s]].insert("*SET_NODE_LIST");
    for (int64_t leg : x.spiders[s]) {
      main << Ri(leg, 10);
      out.connection[leg].insert("*SET_NODE_LIST");
    }
    main << "\n*CONSTRAINED_NODAL_RIGID_BODY\n"
         << Ri(100 + s, 10) << Ri(0, 10) << Ri(10 + s, 10) << "\n";
  }
  main << "*ELEMENT_DISCRETE\n"
       << Ri(950, 8) << Ri(7, 8) << Ri(x.centers[0], 8) << Ri(x.centers[1], 8) << "\n";
  out.connection[x.centers[0]].insert("*ELEMENT_DISCRETE");
  out.connection[x.centers[1]].insert("*ELEMENT_DISCRETE");
  main << "*ELEMENT_MASS\n"
       << Ri(960, 8) << Ri(x.centers[2], 8) << R("1.5", 16) << "\n"
       << "961," << x.mass_node << ",0.1\n";
  out.connection[x.centers[2]].insert("*ELEMENT_MASS");
  out.connection[x.mass_node].insert("*ELEMENT_MASS");
  main << "*LOAD_NODE_POINT\n"
       << Ri(x.force_node, 10) << Ri(3, 10) << Ri(1, 10) << R("1.0", 10) << "\n";
  out.connection[x.force_node].insert("*LOAD_NODE_POINT");
  main << "*BOUNDARY_SPC_NODE\n" << Ri(x.spc_nodes[0], 10) << Ri(0, 10) << Ri(1, 10) << "\n";
  out.connection[x.spc_nodes[0]].insert("*BOUNDARY_SPC_NODE");
  main << "*CONSTRAINED_INTERPOLATION\n"
       << Ri(1, 10) << Ri(x.centers[2], 10) << Ri(123456, 10) << Ri(0, 10) << Ri(1, 10) << "\n";
  out.connection[x.centers[2]].insert("*CONSTRAINED_INTERPOLATION");
  for (int64_t r : x.rbe3_nodes) {
    main << Ri(r, 10) << Ri(123, 10) << R("1.0", 10) << "\n";
    out.connection[r].insert("*CONSTRAINED_INTERPOLATION");
  }
  main << "*ELEMENT_BEAM\n"
       << Ri(980, 8) << Ri(8, 8) << Ri(x.centers[1], 8) << Ri(x.centers[2], 8)
       << Ri(x.rbe3_nodes[0], 8) << "\n";
  for (int64_t id : {x.centers[1], x.centers[2], x.rbe3_nodes[0]}) {
    out.connection[id].insert("*ELEMENT_BEAM");
  }
  main << "*DEFINE_CURVE\n         1\n               0.0               0.0\n"
       << "               1.0               1.0\n*CONTROL_TERMINATION\n       1.0\n"
       << "*FOO_UNKNOWN_KEYWORD\nwhatever, it is kept\n*END\ntext after *END is kept\n";
  out.files[out.main_name] = main.str();
  return out;
}

inline BuiltDeck BuildAbaqusDeck(const ShellMesh& mesh, const OtherDeckOptions& options = {}) {
  BuiltDeck out;
  out.main_name = "deck.inp";
  const Extras x = MakeExtras(mesh);
  std::ostringstream main;
  main << "*HEADING\nshellsmooth test deck, built from a bundled case\n** a comment line\n"
       << "*PREPRINT, ECHO=NO, MODEL=NO\n";
  const int32_t n = mesh.NumNodes();
  std::ostringstream nodes_a, nodes_b;
  for (int32_t i = 0; i < n; ++i) {
    const int64_t id = mesh.node_tags[i];
    const Vec3& p = mesh.xyz[i];
    out.shell_node_ids.push_back(id);
    std::ostringstream& b = (options.include && i >= n / 2) ? nodes_b : nodes_a;
    if (i % 2 == 0) {
      b << id << ", " << FNum(p.x(), 0) << ", " << FNum(p.y(), 0) << ", " << FNum(p.z(), 0) << "\n";
    } else {
      b << "  " << id << "," << FNum(p.x(), 0) << "," << FNum(p.y(), 0) << "," << FNum(p.z(), 0)
        << "\n";
    }
  }
  main << "*NODE, NSET=ALLNODES\n" << nodes_a.str();
  if (options.peer_friendly) {
    for (size_t s = 0; s < x.centers.size(); ++s) {
      main << x.centers[s] << ", " << FNum(x.center_xyz[s].x(), 0) << ", "
           << FNum(x.center_xyz[s].y(), 0) << ", " << FNum(x.center_xyz[s].z(), 0) << "\n";
    }
  }
  if (options.include) {
    main << "*NODE, INPUT=mesh/nodes.inp\n";
    out.files["mesh/nodes.inp"] = nodes_b.str();
  }
  std::map<std::pair<int, bool>, std::ostringstream> blocks;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    std::ostringstream& b = blocks[{mesh.element_face[e], mesh.IsQuad(e)}];
    b << mesh.element_tags[e];
    for (int k = 0; k < mesh.NumCorners(e); ++k)
      b << ", " << mesh.node_tags[mesh.element_nodes[e][k]];
    b << "\n";
    ++out.shells;
  }
  for (auto& [key, text] : blocks) {
    // A keyword line continued on the next (meshio reads one-line keywords only).
    main << "*ELEMENT, TYPE=" << (key.second ? "S4R" : "S3") << ","
         << (options.peer_friendly ? " " : "\n    ") << "ELSET=FACE" << key.first << "\n"
         << text.str();
  }
  main << "*NSET, NSET=EDGE\n";
  for (size_t i = 0; i < x.spc_nodes.size(); ++i) {
    main << x.spc_nodes[i] << ((i % 16 == 15 || i + 1 == x.spc_nodes.size()) ? "\n" : ", ");
    out.connection[x.spc_nodes[i]].insert("*BOUNDARY");
  }
  std::vector<int64_t> sorted(mesh.node_tags.begin(), mesh.node_tags.end());
  std::sort(sorted.begin(), sorted.end());
  const int64_t lo = sorted[sorted.size() / 3], hi = lo + 3;
  main << "*NSET, NSET=GEN, GENERATE\n"
       << lo << ", " << hi << ", 1\n"
       << "*NSET, NSET=BOTH\nEDGE, GEN\n"
       << "*BOUNDARY\nBOTH, 1, 6\n"
       << x.spc_nodes[0] << ", ENCASTRE\n";
  for (int64_t id : sorted) {
    if (id >= lo && id <= hi) out.connection[id].insert("*BOUNDARY");
  }
  if (!options.peer_friendly) {
    main << "*NODE\n";
    for (size_t s = 0; s < x.centers.size(); ++s) {
      main << x.centers[s] << ", " << FNum(x.center_xyz[s].x(), 0) << ", "
           << FNum(x.center_xyz[s].y(), 0) << ", " << FNum(x.center_xyz[s].z(), 0) << "\n";
    }
    main << "*ELEMENT, TYPE=CONN3D2, ELSET=BUSH\n950, " << x.centers[0] << ", " << x.centers[1]
         << "\n*ELEMENT, TYPE=MASS, ELSET=POINTMASS\n960, " << x.mass_node << "\n"
         << "*ELEMENT, TYPE=SPRING2, ELSET=SPRINGS\n970, " << x.centers[2] << ", " << x.force_node
         << "\n";
    out.connection[x.centers[0]].insert("*ELEMENT TYPE=CONN3D2");
    out.connection[x.centers[1]].insert("*ELEMENT TYPE=CONN3D2");
    out.connection[x.mass_node].insert("*ELEMENT TYPE=MASS");
    out.connection[x.centers[2]].insert("*ELEMENT TYPE=SPRING2");
    out.connection[x.force_node].insert("*ELEMENT TYPE=SPRING2");
    // A coupling on the element surface of the first spider's element and a kinematic coupling
    // on a node set, an MPC and an equation.
    main << "*ELSET, ELSET=SPIDER0\n"
         << mesh.element_tags[(mesh.NumElements() / 4)] << "\n"
         << "*SURFACE, TYPE=ELEMENT, NAME=SURF0\nSPIDER0, SPOS\n"
         << "*COUPLING, REF NODE=" << x.centers[0] << ", SURFACE=SURF0, CONSTRAINT NAME=C0\n"
         << "*KINEMATIC\n1, 6\n";
    out.connection[x.centers[0]].insert("*COUPLING");
    for (int64_t leg : x.spiders[0]) out.connection[leg].insert("*COUPLING");
    main << "*NSET, NSET=LEGS1\n";
    for (int64_t leg : x.spiders[1]) main << leg << ", ";
    main << "\n*KINEMATIC COUPLING, REF NODE=" << x.centers[1] << "\nLEGS1, 1, 6\n";
    out.connection[x.centers[1]].insert("*KINEMATIC COUPLING");
    for (int64_t leg : x.spiders[1]) out.connection[leg].insert("*KINEMATIC COUPLING");
    main << "*MPC\nBEAM, " << x.spiders[2][0] << ", " << x.centers[2] << "\n";
    out.connection[x.spiders[2][0]].insert("*MPC");
    out.connection[x.centers[2]].insert("*MPC");
    main << "*EQUATION\n2\n" << x.rbe3_nodes[0] << ", 1, 1.0, " << x.rbe3_nodes[1] << ", 1, -1.0\n";
    out.connection[x.rbe3_nodes[0]].insert("*EQUATION");
    out.connection[x.rbe3_nodes[1]].insert("*EQUATION");
  }
  main << "*MATERIAL, NAME=STEEL\n*ELASTIC\n210000., 0.3\n";
  for (int face : std::set<int>(mesh.element_face.begin(), mesh.element_face.end())) {
    main << "*SHELL SECTION, ELSET=FACE" << face << ", MATERIAL=STEEL\n1.0, 5\n";
  }
  main << "*STEP\n*STATIC\n*CLOAD\n" << x.force_node << ", 2, 10.0\n*END STEP\n";
  out.connection[x.force_node].insert("*CLOAD");
  out.files[out.main_name] = main.str();
  return out;
}

}  // namespace shellsmooth::testing
