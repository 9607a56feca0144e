# The core modules form a DAG below the service (tools/check_include_dag.py on the tree), and
# the check itself fails on a cycle and on a core file including the service or the wire format.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME core_include_dag
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_include_dag.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME core_include_dag_detects
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/include_dag_test.py
                 ${PROJECT_SOURCE_DIR}/tools/check_include_dag.py)
set_tests_properties(core_include_dag core_include_dag_detects PROPERTIES LABELS unit)
