# shellsmooth_deck: analysis decks (Nastran, LS-DYNA, Abaqus) read with their whole text, their
# shell mesh, connection nodes and coordinate systems, and written back with moved nodes only.
shellsmooth_core_module(shellsmooth_deck
  SOURCES
    abaqus_deck.cc
    connection_nodes.cc
    coordinate_system.cc
    deck.cc
    deck_job.cc
    deck_mesh.cc
    deck_reader.cc
    deck_sets.cc
    deck_source.cc
    deck_writer.cc
    lsdyna_deck.cc
    nastran_deck.cc
    number_format.cc
  DEPS shellsmooth_model shellsmooth_base)
