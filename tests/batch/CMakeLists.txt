# Tests of `shellsmooth batch` (client/batch_command.h).

set(batch_lib shellsmooth_cli_smoothing)

# ctest names prefixed "batch." so that `ctest -R batch` selects every test of this folder
# (GoogleTest suite names are PascalCase).
function(batch_add_test name)
  shellsmooth_add_test(${name} ${ARGN} TEST_PREFIX "batch.")
endfunction()

batch_add_test(batch_test batch_test.cc LIBS ${batch_lib} shellsmooth_pipeline absl::strings)
batch_add_test(batch_retry_policy_test retry_policy_test.cc LIBS shellsmooth_remote)
batch_add_test(batch_all_cases_test batch_all_cases_test.cc
  LIBS ${batch_lib} shellsmooth_pipeline absl::strings LABELS slow)

# End to end: the real `shellsmooth batch --server` against the real shellsmooth-server binary
# (127.0.0.1, free port); both binaries come from SHELLSMOOTH_BINARY_DIR/bin.
if(TARGET shellsmooth-server AND TARGET shellsmooth)
  batch_add_test(batch_server_test batch_server_test.cc
    LIBS ${batch_lib} shellsmooth_pipeline absl::strings)
  batch_add_test(batch_server_all_cases_test batch_server_all_cases_test.cc
    LIBS ${batch_lib} shellsmooth_pipeline absl::strings LABELS slow)
  # Analysis decks and select= in-process and with --server: whole decks, byte-identical.
  batch_add_test(batch_deck_test batch_deck_test.cc
    LIBS shellsmooth_deck shellsmooth_files shellsmooth_proto_convert)
  foreach(t batch_server_test batch_server_all_cases_test batch_deck_test)
    add_dependencies(${t} shellsmooth shellsmooth-server)
  endforeach()
endif()
