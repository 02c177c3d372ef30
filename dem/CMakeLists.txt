# dem: the discrete-element engine. Depends on nothing of ours; OpenMP only.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(gi_dem
  material.cpp
  time_step.cpp
  neighbor_list.cpp
  engine.cpp
  contact_batch.cpp
  impact_setup.cpp
)
add_library(gi::dem ALIAS gi_dem)
gi_expose_headers(gi_dem dem)
target_link_libraries(gi_dem PUBLIC OpenMP::OpenMP_CXX PRIVATE gi_warnings)
# The batched contact law: no fused multiply-add (each vector lane rounds as the scalar law) and
# no errno from sqrt (so that it vectorizes); see contact_batch.hpp.
set_source_files_properties(contact_batch.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno")
