# Benchmarks: built with the project, run by scripts/run-bench (never as tests).
add_executable(models_bench models_bench.cpp)
target_link_libraries(models_bench PRIVATE gi::models fmt::fmt gi_warnings)
set_target_properties(models_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(fitting_bench fitting_bench.cpp)
target_link_libraries(fitting_bench PRIVATE gi::fitting fmt::fmt gi_warnings)
set_target_properties(fitting_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
