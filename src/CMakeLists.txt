# src/: the I/O shared by the tools (model files, later scenes and traces) and one folder
# per tool with its small core and main().
add_library(gi_io
  io/input_error.cpp
  io/atomic_file.cpp
  io/checked_file.cpp
  io/model_file.cpp
  io/hdf5_handle.cpp
  io/trace_file.cpp
  io/svg_plot.cpp
  io/bed_text.cpp
)
add_library(gi::io ALIAS gi_io)
target_include_directories(gi_io PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(gi_io PUBLIC gi::models gi::fitting nlohmann_json::nlohmann_json
                            PRIVATE gi_warnings HDF5::HDF5)

# The shell every tool's main() shares: one-line errors, exit statuses, a checked stdout.
add_library(gi_tool_main io/tool_main.cpp)
target_link_libraries(gi_tool_main PUBLIC gi::io PRIVATE CLI11::CLI11 fmt::fmt gi_warnings)

add_library(gi_predict predict_depth/prediction.cpp)
target_link_libraries(gi_predict PUBLIC gi::models PRIVATE gi_warnings fmt::fmt nlohmann_json::nlohmann_json)

add_executable(predict_depth predict_depth/main.cpp)
target_link_libraries(predict_depth PRIVATE gi_tool_main gi_predict gi::io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(predict_depth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_library(gi_fit_report poncelet_fit/report.cpp)
target_link_libraries(gi_fit_report PUBLIC gi::fitting gi::io PRIVATE gi_warnings fmt::fmt)

add_executable(poncelet_fit poncelet_fit/main.cpp)
target_link_libraries(poncelet_fit PRIVATE gi_tool_main gi_fit_report gi::io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(poncelet_fit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_library(gi_dem_run dem_run/scene.cpp dem_run/bed.cpp dem_run/impact.cpp dem_run/output.cpp
            dem_run/lammps.cpp)
target_link_libraries(gi_dem_run PUBLIC gi::dem gi::io PRIVATE gi_warnings tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(gi_dem_run PRIVATE GI_SCENE_DIR="${PROJECT_SOURCE_DIR}/data/scenes")

add_executable(dem_run dem_run/main.cpp)
target_link_libraries(dem_run PRIVATE gi_tool_main gi_dem_run gi::io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(dem_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The Python module (docs/python.md): build/python/granimpact*.so; PYTHONPATH=build/python.
if(GI_BUILD_PYTHON)
  pybind11_add_module(granimpact python/granimpact.cpp)
  target_link_libraries(granimpact PRIVATE gi_predict gi_fit_report gi_dem_run gi_tool_main gi::io
                                           fmt::fmt nlohmann_json::nlohmann_json gi_warnings)
  set_target_properties(granimpact PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
endif()
