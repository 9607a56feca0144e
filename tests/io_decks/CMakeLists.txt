# Tests of core/deck (analysis decks: Nastran, LS-DYNA, Abaqus) on decks built from the bundled
# cases.
shellsmooth_add_test(io_decks_test
  number_format_test.cc
  coordinate_system_test.cc
  nastran_deck_test.cc
  lsdyna_deck_test.cc
  abaqus_deck_test.cc
  deck_memory_test.cc
  deck_robustness_test.cc
  deck_sets_test.cc
  LIBS shellsmooth_deck shellsmooth_files)
