include(GoogleTest)

# The tests' own helpers (tests/...) under a root of their own, as each library's headers are.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/tests)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tests ${PROJECT_BINARY_DIR}/include/tests/tests SYMBOLIC)
include_directories(${PROJECT_BINARY_DIR}/include/tests)

# Labels: unit (fast, pure cores), tools (end-to-end runs of the command-line tools),
# slow (run apart: ctest -L slow).

# Registers a suite's tests twice over: those of the suites named Threads* (two OpenMP threads)
# run one at a time, the rest in parallel with everything else.
function(gi_discover_thread_split target label timeout)
  gtest_discover_tests(${target} TEST_FILTER "-Threads*" DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                       ENVIRONMENT OMP_WAIT_POLICY=passive)
  gtest_discover_tests(${target} TEST_FILTER "Threads*" DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                       RUN_SERIAL TRUE ENVIRONMENT OMP_WAIT_POLICY=passive)
endfunction()
add_executable(models_test
  models/quadrature_test.cpp
  models/exponential_moments_test.cpp
  models/forms_test.cpp
  models/closed_forms_test.cpp
  models/solver_agreement_test.cpp
  models/stress_test.cpp
  models/scaling_law_test.cpp
)
target_link_libraries(models_test PRIVATE gi::models gi_warnings GTest::gtest_main)
gtest_discover_tests(models_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)

add_executable(io_test io/model_file_test.cpp io/file_integrity_test.cpp)
target_link_libraries(io_test PRIVATE gi::model_io gi_tool_main gi_warnings GTest::gtest_main)
gtest_discover_tests(io_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)

add_executable(tools_test tools/predict_depth_test.cpp)
target_link_libraries(tools_test PRIVATE gi::models gi_warnings GTest::gtest_main)
target_compile_definitions(tools_test PRIVATE
  GI_PREDICT_DEPTH="$<TARGET_FILE:predict_depth>"
  GI_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(tools_test predict_depth)
gtest_discover_tests(tools_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools TIMEOUT 300)

# predict_depth --uncertainty: propagation against sampling, fits against their truth (~10 s).
add_executable(uncertainty_test tools/uncertainty_test.cpp)
target_link_libraries(uncertainty_test PRIVATE gi_predict gi::fitting gi_warnings GTest::gtest_main)
gtest_discover_tests(uncertainty_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)

add_executable(fitting_test fitting/calibration_test.cpp fitting/stress_test.cpp fitting/trace_test.cpp
               fitting/model_selection_test.cpp)
target_link_libraries(fitting_test PRIVATE gi::fitting gi_warnings GTest::gtest_main)
gtest_discover_tests(fitting_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)

add_executable(poncelet_fit_test tools/poncelet_fit_test.cpp)
target_link_libraries(poncelet_fit_test PRIVATE gi::model_io gi::fitting gi_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(poncelet_fit_test PRIVATE
  GI_PONCELET_FIT="$<TARGET_FILE:poncelet_fit>"
  GI_PREDICT_DEPTH="$<TARGET_FILE:predict_depth>"
  GI_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(poncelet_fit_test poncelet_fit predict_depth)
gtest_discover_tests(poncelet_fit_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools TIMEOUT 300)

add_executable(dem_test dem/contact_theory_test.cpp dem/contact_batch_test.cpp dem/engine_test.cpp)
target_link_libraries(dem_test PRIVATE gi::dem gi_warnings GTest::gtest_main)
# Tests that run two OpenMP threads are the suites named Threads*: they run alone (RUN_SERIAL),
# since two two-thread tests side by side on two cores wait at every barrier for a core (CI saw
# a 24 s test pass 300 s that way), and they wait passively rather than spin.
gi_discover_thread_split(dem_test unit 300)

add_executable(dem_run_test dem_run/scene_test.cpp dem_run/impact_rules_test.cpp)
target_link_libraries(dem_run_test PRIVATE gi_dem_run gi_warnings GTest::gtest_main)
gtest_discover_tests(dem_run_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)

add_executable(dem_run_tool_test tools/dem_run_test.cpp)
target_link_libraries(dem_run_tool_test PRIVATE gi_dem_run gi::model_io gi_warnings GTest::gtest_main)
target_compile_definitions(dem_run_tool_test PRIVATE GI_DEM_RUN="$<TARGET_FILE:dem_run>")
add_dependencies(dem_run_tool_test dem_run)
gi_discover_thread_split(dem_run_tool_test tools 600)

add_executable(dem_stress_test tools/dem_stress_test.cpp)
target_link_libraries(dem_stress_test PRIVATE gi::model_io gi_warnings GTest::gtest_main)
target_compile_definitions(dem_stress_test PRIVATE GI_DEM_RUN="$<TARGET_FILE:dem_run>")
add_dependencies(dem_stress_test dem_run)
gtest_discover_tests(dem_stress_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools TIMEOUT 600)

add_executable(lammps_test tools/lammps_test.cpp)
target_link_libraries(lammps_test PRIVATE gi_dem_run gi::io gi_warnings GTest::gtest_main)
target_compile_definitions(lammps_test PRIVATE GI_DEM_RUN="$<TARGET_FILE:dem_run>"
                           GI_PONCELET_FIT="$<TARGET_FILE:poncelet_fit>")
add_dependencies(lammps_test dem_run poncelet_fit)
gtest_discover_tests(lammps_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools TIMEOUT 600)

# The paper-reproduction pipeline end to end on the small scene (about 3 minutes on one core).
add_test(NAME ReproducePaperSmallScale COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/reproduce_paper_test.sh)
set_tests_properties(ReproducePaperSmallScale PROPERTIES LABELS tools TIMEOUT 900)
# Its predictive test (leave-one-out) on noise-free traces of a known model (about 10 s).
add_test(NAME ReproducePaperHoldoutKnownModel COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/holdout_test.sh)
set_tests_properties(ReproducePaperHoldoutKnownModel PROPERTIES LABELS tools TIMEOUT 300)

# The floor rule that keeps floor-limited impacts out of the paper fits (under a second).
add_test(NAME FloorClearance COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/floor_clearance_test.py)
set_tests_properties(FloorClearance PROPERTIES LABELS tools TIMEOUT 60)

# The layering (docs/architecture.md): each library's sources see the headers of the libraries
# it depends on and fail to compile an include of any other (a few seconds).
add_test(NAME Layering COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/layering_test.py
                               ${PROJECT_BINARY_DIR})
set_tests_properties(Layering PROPERTIES LABELS unit TIMEOUT 120)

# The report's large-H verdict (Fig. 3) on synthetic depths of known slope, its hold-out and
# container tables on synthetic summaries of known ratios (under a second).
add_test(NAME PaperReport COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/paper_report_test.py)
set_tests_properties(PaperReport PROPERTIES LABELS tools TIMEOUT 60)

add_executable(reference_data_test tools/reference_data_test.cpp)
target_link_libraries(reference_data_test PRIVATE gi::model_io gi_warnings GTest::gtest_main)
target_compile_definitions(reference_data_test PRIVATE GI_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(reference_data_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 60)

# The benchmarks' command lines (bench/ runs them by its own command; these only check that each
# answers --help without running, and that a bad option is refused with one line).
foreach(bench models_bench fitting_bench dem_bench impact_bench)
  add_test(NAME BenchHelp.${bench} COMMAND $<TARGET_FILE:${bench}> --help)
  set_tests_properties(BenchHelp.${bench} PROPERTIES LABELS unit TIMEOUT 30
                       PASS_REGULAR_EXPRESSION "Usage: ")
endforeach()
add_test(NAME BenchHelp.impact_bench_rejects_unknown_case
         COMMAND $<TARGET_FILE:impact_bench> --cases ref,fast)
set_tests_properties(BenchHelp.impact_bench_rejects_unknown_case PROPERTIES LABELS unit TIMEOUT 30
                     PASS_REGULAR_EXPRESSION "--cases: fast not in \\{ref,auto,")
add_test(NAME BenchHelp.dem_bench_rejects_missing_bed COMMAND $<TARGET_FILE:dem_bench> /nonexistent/bed.txt)
set_tests_properties(BenchHelp.dem_bench_rejects_missing_bed PROPERTIES LABELS unit TIMEOUT 30
                     PASS_REGULAR_EXPRESSION "bed: File does not exist: /nonexistent/bed.txt")

# scripts/bed_motion.py (could the bed sleep?) on a synthetic snapshot of known motion (under a second).
add_test(NAME BedMotion COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/bed_motion_test.py)
set_tests_properties(BedMotion PROPERTIES LABELS tools TIMEOUT 60)

# Malformed inputs for every reader and option of the three tools, from a seed
# (tests/tools/fuzz_inputs.py; docs/stress-tests.md, "Bad input"): 200 cases here, 1000 under slow.
add_test(NAME FuzzInputs COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/fuzz_inputs.py
         --bin ${PROJECT_BINARY_DIR}/bin --cases 200 --seed 1 --jobs 2)
set_tests_properties(FuzzInputs PROPERTIES LABELS tools TIMEOUT 900)
add_test(NAME FuzzInputsSlow COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/fuzz_inputs.py
         --bin ${PROJECT_BINARY_DIR}/bin --cases 1000 --seed 2 --jobs 2)
set_tests_properties(FuzzInputsSlow PROPERTIES LABELS slow TIMEOUT 1800)
# Each tool against a read-only folder and a full filesystem (tmpfs mounts: root only; skipped,
# and reported as skipped, otherwise).
foreach(fault unwritable full)
  add_test(NAME OutputFaults.${fault}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/output_faults_test.py
           --bin ${PROJECT_BINARY_DIR}/bin ${fault})
  set_tests_properties(OutputFaults.${fault} PROPERTIES LABELS tools TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endforeach()

# The Python module (tests/python, pytest): the bindings against exact solutions, the tools' files
# and their error contract, Ctrl-C during a DEM impact, and the docs/python.md example as a script.
if(GI_BUILD_PYTHON)
  add_test(NAME Python.granimpact
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.granimpact PROPERTIES LABELS tools TIMEOUT 900
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GI_BIN=${PROJECT_BINARY_DIR}/bin")
endif()
