include(GoogleTest)

# Labels: unit (fast, pure cores), tools (end-to-end runs of the command-line tools),
# slow (run apart: ctest -L slow).
add_executable(models_test
  models/quadrature_test.cpp
  models/forms_test.cpp
  models/closed_forms_test.cpp
  models/solver_agreement_test.cpp
)
target_link_libraries(models_test PRIVATE gi::models gi_warnings GTest::gtest_main)
gtest_discover_tests(models_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
