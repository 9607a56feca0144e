# shellsmooth_selection: what a job holds fixed besides a deck's connection nodes — id files
# (--fix-nodes, --select elements=), an input's named sets (deck sets, MSH physical groups) and
# element selections — resolved on the mesh being smoothed. The CLI and the server share it.
shellsmooth_core_module(shellsmooth_selection
  SOURCES id_file.cc named_sets.cc element_selection.cc
  DEPS shellsmooth_deck shellsmooth_msh shellsmooth_model shellsmooth_base absl::flat_hash_set)
