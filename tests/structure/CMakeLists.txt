# The core modules form a DAG below the service (tools/check_include_dag.py on the tree), and
# the check itself fails on a cycle and on a core file including the service or the wire format.
# Run by Debian's python3, like the other script tests; configuring does not need Python (the
# container's build stage has none).
add_test(NAME core_include_dag
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_include_dag.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME core_include_dag_detects
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_dag_test.py
                 ${PROJECT_SOURCE_DIR}/tools/check_include_dag.py)
set_tests_properties(core_include_dag core_include_dag_detects PROPERTIES LABELS unit)
