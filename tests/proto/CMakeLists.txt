# The wire schema passes `buf lint` (Buf's STANDARD rules).
add_test(NAME proto_buf_lint
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/buf_lint.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(proto_buf_lint PROPERTIES LABELS unit TIMEOUT 300 RESOURCE_LOCK build_tree_npm)

# Wire-to-model conversion: sizes checked against each other without 32-bit overflow.
shellsmooth_add_test(proto_convert_bounds_test convert_bounds_test.cc
  LIBS shellsmooth_proto_convert)
