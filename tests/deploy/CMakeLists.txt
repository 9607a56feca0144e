# Offline validation of deploy/ (Kubernetes manifests + kustomize renderings) and the Dockerfile
# lint, with npm packages installed into the build tree (never into the repository).
# Skipped with a message when node/npm/kubectl are missing; the npm install needs the registry
# (or a warm npm cache) once per build tree.
find_program(SHELLSMOOTH_NODE node)
find_program(SHELLSMOOTH_NPM npm)
find_program(SHELLSMOOTH_KUBECTL kubectl)
if(NOT SHELLSMOOTH_NODE OR NOT SHELLSMOOTH_NPM OR NOT SHELLSMOOTH_KUBECTL)
  message(STATUS "tests/deploy: skipped (needs node, npm and kubectl on PATH)")
  return()
endif()

set(deploy_npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/package.json ${deploy_npm_dir}/package.json COPYONLY)

# Fixture: npm install into the build tree (no-op when node_modules is up to date).
add_test(NAME deploy_npm_install
  COMMAND ${SHELLSMOOTH_NPM} install --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${deploy_npm_dir})
set_tests_properties(deploy_npm_install PROPERTIES
  FIXTURES_SETUP deploy_npm LABELS deploy TIMEOUT 600)

# Every manifest, every kustomize rendering, the TypeScript check and the Dockerfile lint.
add_test(NAME deploy_validate
  COMMAND ${SHELLSMOOTH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/validate.mjs
    --repo ${PROJECT_SOURCE_DIR} --work ${deploy_npm_dir}/check --modules ${deploy_npm_dir}/node_modules)
# Deliberately broken copies (misspelled fields, wrong types, bad enum, ...) must fail.
add_test(NAME deploy_validate_catches_broken
  COMMAND ${SHELLSMOOTH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/validate.mjs
    --repo ${PROJECT_SOURCE_DIR} --work ${deploy_npm_dir}/selftest --modules ${deploy_npm_dir}/node_modules
    --self-test)
set_tests_properties(deploy_validate deploy_validate_catches_broken PROPERTIES
  FIXTURES_REQUIRED deploy_npm LABELS deploy TIMEOUT 900)
