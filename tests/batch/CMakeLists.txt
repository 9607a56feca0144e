# Tests of `shellsmooth batch` (client/batch_command.h). They need the smoothing driver
# (shellsmooth_smoothing) and the report conversion (smoothing_convert.cc); until both exist
# the tests are not built (a STATUS message says so).
if(NOT TARGET shellsmooth_smoothing OR NOT TARGET shellsmooth_remote OR
   NOT EXISTS ${PROJECT_SOURCE_DIR}/proto/convert/smoothing_convert.cc)
  message(STATUS "tests/batch: skipped (shellsmooth_smoothing, shellsmooth_remote or "
                 "smoothing_convert.cc not there yet)")
  return()
endif()

set(batch_lib shellsmooth_cli_smoothing)

shellsmooth_add_test(batch_test batch_test.cc LIBS ${batch_lib} shellsmooth_smoothing absl::strings)
shellsmooth_add_test(batch_all_cases_test batch_all_cases_test.cc
  LIBS ${batch_lib} shellsmooth_smoothing absl::strings LABELS slow)
