# Service tests: in-process (every RPC) and smoke tests of the real binary on loopback.
if(TARGET shellsmooth_service AND TARGET shellsmooth_remote)
  shellsmooth_add_test(server_service_test service_test.cc
    LIBS shellsmooth_service shellsmooth_remote)
  shellsmooth_add_test(server_state_store_test state_store_test.cc LIBS shellsmooth_service)
  # Analysis decks over the service: whole in, whole out, includes refused, state-dir replay.
  shellsmooth_add_test(server_service_deck_test service_deck_test.cc
    LIBS shellsmooth_service shellsmooth_remote)
  # SmoothOptions.fix_sets / select resolved on MSH and deck uploads, state-dir replay.
  shellsmooth_add_test(server_service_sets_test service_sets_test.cc
    LIBS shellsmooth_service shellsmooth_remote)
  shellsmooth_add_test(server_json_log_test json_log_test.cc LIBS shellsmooth_service)
  shellsmooth_add_test(server_limits_test service_limits_test.cc
    LIBS shellsmooth_service shellsmooth_remote)
  # CAD geometry uploads (STEP, facet_deflection), when the server reads CAD (OpenCASCADE).
  if(TARGET shellsmooth_cad)
    shellsmooth_add_test(server_service_cad_test service_cad_test.cc
      LIBS shellsmooth_service shellsmooth_remote)
  endif()
  # With the counting allocator of tests/io_memory: the estimates bound the measured peaks.
  shellsmooth_add_test(server_memory_estimate_test memory_estimate_test.cc
    ${PROJECT_SOURCE_DIR}/tests/io_memory/counting_allocator.cc
    LIBS shellsmooth_service shellsmooth_cad_geometry)
endif()
# libFuzzer target (clang, -DSHELLSMOOTH_FUZZ=ON): the upload assembler and decoders on
# arbitrary upload streams, seeded with real uploads of the smoke case (written by
# upload_fuzz_seeds); ctest label "fuzz" runs it 60 s.
if(SHELLSMOOTH_FUZZ AND TARGET shellsmooth_service)
  add_executable(upload_fuzz upload_fuzz.cc)
  target_compile_options(upload_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(upload_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(upload_fuzz PRIVATE shellsmooth_service shellsmooth_warnings)
  add_executable(upload_fuzz_seeds upload_fuzz_seeds.cc)
  target_link_libraries(upload_fuzz_seeds PRIVATE shellsmooth_service shellsmooth_warnings)
  set(upload_fuzz_dir ${CMAKE_CURRENT_BINARY_DIR}/upload_fuzz)
  add_test(NAME upload_fuzz_seeds
           COMMAND upload_fuzz_seeds ${upload_fuzz_dir}/seeds
                   ${PROJECT_SOURCE_DIR}/tests/data/smoke_bent_strip
                   ${PROJECT_SOURCE_DIR}/tests/io_formats/decks/same_mesh_small.bdf)
  set_tests_properties(upload_fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP upload_seeds)
  file(MAKE_DIRECTORY ${upload_fuzz_dir}/corpus)
  add_test(NAME upload_fuzz
           COMMAND upload_fuzz -max_total_time=60 -timeout=10 -rss_limit_mb=2048
                   -max_len=131072 ${upload_fuzz_dir}/corpus ${upload_fuzz_dir}/seeds)
  set_tests_properties(upload_fuzz PROPERTIES LABELS fuzz TIMEOUT 180
                       FIXTURES_REQUIRED upload_seeds)
endif()
if(TARGET shellsmooth_service)
  shellsmooth_add_test(server_service_slow_test service_slow_test.cc
    LIBS shellsmooth_service LABELS slow)
endif()

# Smoke tests of the real binary (127.0.0.1, free port), driven by /usr/bin/python3.
if(TARGET shellsmooth-server)
  # deploy/base's memory budget and the server's defaults add up under the container limit.
  add_test(NAME server_deploy_budget
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy_budget_test.py
                   ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(server_deploy_budget PROPERTIES TIMEOUT 120 LABELS unit)
  if(NOT TARGET shellsmooth_python_stubs)
    add_subdirectory(${PROJECT_SOURCE_DIR}/client/python ${CMAKE_BINARY_DIR}/client_python)
  endif()
  foreach(mode basic tls load)
    add_test(NAME server_smoke_${mode}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.py
                     ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${mode})
    set_tests_properties(server_smoke_${mode} PROPERTIES TIMEOUT 600 LABELS smoke
                         RESOURCE_LOCK build_tree_npm)
  endforeach()
  set_tests_properties(server_smoke_load PROPERTIES LABELS "smoke;slow")
  # --state-dir and the drain on the real binary: SIGKILL / SIGTERM and restart, results
  # byte-identical to the in-process CLI run, corrupt files never served.
  if(TARGET shellsmooth)
    foreach(mode crash drain corrupt)
      add_test(NAME server_state_dir_${mode}
               COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/state_dir_test.py
                       ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${mode})
      set_tests_properties(server_state_dir_${mode} PROPERTIES TIMEOUT 600 LABELS smoke)
    endforeach()
  endif()
  # --metrics-listen: the Prometheus page moves with the load and agrees with ListJobs.
  add_test(NAME server_metrics
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/metrics_test.py
                   ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(server_metrics PROPERTIES TIMEOUT 300 LABELS smoke)
  # The acceptance checks of bounded memory and admission on the real binaries, and 60 s of
  # mixed hostile load (64 clients) with the server's RSS under its budget.
  foreach(mode acceptance mixed)
    add_test(NAME server_limits_${mode}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/load_limits_test.py
                     ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${mode})
    set_tests_properties(server_limits_${mode} PROPERTIES TIMEOUT 900 LABELS "smoke;slow"
                         RUN_SERIAL TRUE)
  endforeach()
endif()

# ThreadSanitizer (.ci/tsan, preset tsan): the concurrency stress of the job machinery and the
# RPCs. It also runs in every other build (about 10 s in Release).
if(TARGET shellsmooth_service)
  shellsmooth_add_test(server_concurrency_stress_test concurrency_stress_test.cc
    LIBS shellsmooth_service)
endif()
