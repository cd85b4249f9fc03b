# Schema validation of the deployment files (label `unit`): deploy/k8s against the Kubernetes
# schemas (kubernetes-models, strict: unknown fields fail), deploy/compose.yaml against the
# compose-spec schema, plus the project's rules for both (tests/deploy/validate.mjs), and a self
# test that each kind of broken manifest is reported. The npm packages are pinned by
# package-lock.json and installed once into the build tree (deploy_validators_install).
find_program(ROTORDEM_NODE node)
find_program(ROTORDEM_DEPLOY_NPM npm)
set(_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_modules ${CMAKE_CURRENT_BINARY_DIR}/node)
if(NOT ROTORDEM_NODE OR NOT ROTORDEM_DEPLOY_NPM)
  add_test(NAME deploy_validators_missing
    COMMAND ${CMAKE_COMMAND} -E echo
      "node and npm were not found when rotordem was configured: scripts/install_deps.sh installs them")
  set_tests_properties(deploy_validators_missing PROPERTIES WILL_FAIL TRUE LABELS unit)
  return()
endif()

add_test(NAME deploy_validators_install
  COMMAND bash ${_dir}/npm_ci.sh ${_dir} ${_modules} ${ROTORDEM_DEPLOY_NPM})
set_tests_properties(deploy_validators_install PROPERTIES
  FIXTURES_SETUP deploy_validators TIMEOUT 300 LABELS unit)

file(GLOB _k8s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/k8s/*.yaml
     ${PROJECT_SOURCE_DIR}/deploy/k8s/autoscaling/*.yaml)
add_test(NAME deploy_k8s_schema COMMAND ${ROTORDEM_NODE} ${_dir}/validate.mjs k8s ${_k8s})
add_test(NAME deploy_compose_schema
  COMMAND ${ROTORDEM_NODE} ${_dir}/validate.mjs compose ${PROJECT_SOURCE_DIR}/deploy/compose.yaml)
add_test(NAME deploy_validators_selftest
  COMMAND ${ROTORDEM_NODE} ${_dir}/selftest.mjs ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_k8s_schema deploy_compose_schema deploy_validators_selftest PROPERTIES
  FIXTURES_REQUIRED deploy_validators TIMEOUT 120 LABELS unit
  ENVIRONMENT "ROTORDEM_DEPLOY_NODE_MODULES=${_modules}")
