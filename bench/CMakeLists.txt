# Benchmarks: built with the project, run by scripts/run-bench (never as tests).
add_executable(models_bench models_bench.cpp)
target_link_libraries(models_bench PRIVATE gi::models CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(models_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(fitting_bench fitting_bench.cpp)
target_link_libraries(fitting_bench PRIVATE gi::fitting gi::model_io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(fitting_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE gi::dem gi::io CLI11::CLI11 fmt::fmt gi_warnings)
target_compile_definitions(dem_bench PRIVATE GI_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
set_target_properties(dem_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(impact_bench impact_bench.cpp)
target_link_libraries(impact_bench PRIVATE gi_dem_run CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(impact_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
