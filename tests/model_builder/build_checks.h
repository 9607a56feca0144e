// Invariant checks shared by the builder tests (synthetic documents and real cases).
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <tuple>
#include <vector>

#include "core/brep/brep.h"
#include "core/brep/msh_document.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::testing {

// Every loop chains: the end vertex of each use is the start vertex of the next (cyclically).
inline void ExpectLoopsChain(const Brep& brep) {
  for (const BrepFace& face : brep.faces) {
    for (const auto& loop : face.loops) {
      ASSERT_FALSE(loop.empty());
      for (size_t k = 0; k < loop.size(); ++k) {
        const CurveUse& a = loop[k];
        const CurveUse& b = loop[(k + 1) % loop.size()];
        const BrepCurve& ca = brep.curves[a.curve];
        const BrepCurve& cb = brep.curves[b.curve];
        const int end = a.reversed ? ca.start_vertex : ca.end_vertex;
        const int start = b.reversed ? cb.end_vertex : cb.start_vertex;
        EXPECT_EQ(end, start) << "face " << face.tag << " loop use " << k;
      }
    }
  }
}

// The two meshes have the same node tags, coordinates, classification, elements (tags,
// connectivity, faces), lines and point elements.
inline void ExpectSameMesh(const ShellMesh& a, const ShellMesh& b) {
  EXPECT_EQ(a.node_tags, b.node_tags);
  EXPECT_EQ(a.xyz, b.xyz);
  EXPECT_EQ(a.classification, b.classification);
  EXPECT_EQ(a.element_tags, b.element_tags);
  EXPECT_EQ(a.element_nodes, b.element_nodes);
  EXPECT_EQ(a.element_face, b.element_face);
  ASSERT_EQ(a.lines.size(), b.lines.size());
  for (size_t i = 0; i < a.lines.size(); ++i) {
    EXPECT_EQ(a.lines[i].tag, b.lines[i].tag);
    EXPECT_EQ(a.lines[i].curve_tag, b.lines[i].curve_tag);
    EXPECT_EQ(a.lines[i].nodes, b.lines[i].nodes);
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].tag, b.points[i].tag);
    EXPECT_EQ(a.points[i].vertex_tag, b.points[i].vertex_tag);
    EXPECT_EQ(a.points[i].node, b.points[i].node);
  }
}

// Blocks of the two documents hold the same entities, tags and node tags (block order of
// elements may differ: the output groups points, lines, shells).
inline void ExpectSameBlocks(const MshDocument& in, const MshDocument& out) {
  // Empty input blocks (gmsh writes one per entity, also without nodes) have no counterpart.
  std::vector<const MshNodeBlock*> in_nodes;
  for (const MshNodeBlock& b : in.node_blocks) {
    if (!b.tags.empty()) in_nodes.push_back(&b);
  }
  ASSERT_EQ(in_nodes.size(), out.node_blocks.size());
  for (size_t i = 0; i < in_nodes.size(); ++i) {
    EXPECT_EQ(in_nodes[i]->entity_dim, out.node_blocks[i].entity_dim);
    EXPECT_EQ(in_nodes[i]->entity_tag, out.node_blocks[i].entity_tag);
    EXPECT_EQ(in_nodes[i]->tags, out.node_blocks[i].tags);
    EXPECT_EQ(in_nodes[i]->xyz, out.node_blocks[i].xyz);
  }
  std::map<std::tuple<int, int, int>, const MshElementBlock*> by_key;
  for (const MshElementBlock& b : in.element_blocks) {
    if (b.tags.empty()) continue;
    by_key[{b.entity_dim, b.entity_tag, b.element_type}] = &b;
  }
  ASSERT_EQ(by_key.size(), out.element_blocks.size());
  for (const MshElementBlock& b : out.element_blocks) {
    auto it = by_key.find({b.entity_dim, b.entity_tag, b.element_type});
    ASSERT_NE(it, by_key.end()) << "dim " << b.entity_dim << " tag " << b.entity_tag;
    EXPECT_EQ(it->second->nodes_per_element, b.nodes_per_element);
    EXPECT_EQ(it->second->tags, b.tags);
    EXPECT_EQ(it->second->node_tags, b.node_tags);
  }
  EXPECT_EQ(in.entities.points.size(), out.entities.points.size());
  EXPECT_EQ(in.entities.curves.size(), out.entities.curves.size());
  EXPECT_EQ(in.entities.surfaces.size(), out.entities.surfaces.size());
}

}  // namespace shellsmooth::testing
