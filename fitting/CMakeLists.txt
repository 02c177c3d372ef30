# fitting: calibration of the Poncelet forms to impact traces. Depends on models; NLopt and
# Eigen stay inside this folder (PRIVATE).
add_library(gi_fitting
  trace.cpp
  model_family.cpp
  nlopt_search.cpp
  levenberg_marquardt.cpp
  calibration.cpp
  model_selection.cpp
  form_error.cpp
  synthetic_trace.cpp
)
add_library(gi::fitting ALIAS gi_fitting)
gi_expose_headers(gi_fitting fitting)
target_link_libraries(gi_fitting PUBLIC gi::models PRIVATE gi_warnings NLopt::nlopt Eigen3::Eigen)
