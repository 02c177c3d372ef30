# src/: the I/O shared by the tools (model files, later scenes and traces) and one folder
# per tool with its small core and main().
# gi_io: files written whole or not at all, checksummed files, HDF5 handles, one-line input
# errors, SVG plots, text beds, the version. Depends on nothing of ours (dem_run links it).
add_library(gi_io
  io/input_error.cpp
  io/atomic_file.cpp
  io/checked_file.cpp
  io/hdf5_handle.cpp
  io/svg_plot.cpp
  io/bed_text.cpp
)
add_library(gi::io ALIAS gi_io)
gi_expose_headers(gi_io src/io)
target_include_directories(gi_io PUBLIC ${PROJECT_BINARY_DIR}/include/version)
target_link_libraries(gi_io PRIVATE gi_warnings HDF5::HDF5)

# gi_model_io: model files (JSON) and impact traces (CSV, HDF5), the data of the drag laws.
add_library(gi_model_io model_io/model_file.cpp model_io/trace_file.cpp)
add_library(gi::model_io ALIAS gi_model_io)
gi_expose_headers(gi_model_io src/model_io)
target_link_libraries(gi_model_io PUBLIC gi::io gi::models gi::fitting nlohmann_json::nlohmann_json
                                  PRIVATE gi_warnings)

# The shell every tool's main() shares: one-line errors, exit statuses, a checked stdout.
add_library(gi_tool_main io/tool_main.cpp)
target_link_libraries(gi_tool_main PUBLIC gi::io PRIVATE CLI11::CLI11 fmt::fmt gi_warnings)

add_library(gi_predict predict_depth/prediction.cpp)
gi_expose_headers(gi_predict src/predict_depth)
target_link_libraries(gi_predict PUBLIC gi::models PRIVATE gi_warnings fmt::fmt nlohmann_json::nlohmann_json)

add_executable(predict_depth predict_depth/main.cpp)
target_link_libraries(predict_depth PRIVATE gi_tool_main gi_predict gi::model_io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(predict_depth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_library(gi_fit_report poncelet_fit/report.cpp)
gi_expose_headers(gi_fit_report src/poncelet_fit)
target_link_libraries(gi_fit_report PUBLIC gi::fitting gi::model_io PRIVATE gi_warnings fmt::fmt)

add_executable(poncelet_fit poncelet_fit/main.cpp)
target_link_libraries(poncelet_fit PRIVATE gi_tool_main gi_fit_report gi::model_io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(poncelet_fit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_library(gi_dem_run dem_run/scene.cpp dem_run/bed.cpp dem_run/impact.cpp dem_run/output.cpp
            dem_run/lammps.cpp)
gi_expose_headers(gi_dem_run src/dem_run)
target_link_libraries(gi_dem_run PUBLIC gi::dem gi::io PRIVATE gi_warnings tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(gi_dem_run PRIVATE GI_SCENE_DIR="${PROJECT_SOURCE_DIR}/data/scenes")

add_executable(dem_run dem_run/main.cpp)
target_link_libraries(dem_run PRIVATE gi_tool_main gi_dem_run gi::io CLI11::CLI11 fmt::fmt gi_warnings)
set_target_properties(dem_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The Python module (docs/python.md): build/python/granimpact*.so; PYTHONPATH=build/python.
if(GI_BUILD_PYTHON)
  pybind11_add_module(granimpact python/granimpact.cpp)
  target_link_libraries(granimpact PRIVATE gi_predict gi_fit_report gi_dem_run gi_tool_main gi::model_io
                                           fmt::fmt nlohmann_json::nlohmann_json gi_warnings)
  set_target_properties(granimpact PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
endif()
