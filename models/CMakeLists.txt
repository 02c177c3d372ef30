# models: the Poncelet drag laws and their two solvers. Depends on nothing of ours;
# SUNDIALS is linked PRIVATE so its headers stay inside this folder.
add_library(gi_models
  parametric_form.cpp
  depth_resistance.cpp
  velocity_drag.cpp
  forms/linear_resistance.cpp
  forms/quadratic_resistance.cpp
  forms/exponential_resistance.cpp
  forms/constant_drag.cpp
  forms/two_regime_drag.cpp
  form_registry.cpp
  poncelet_model.cpp
  depth_space_solver.cpp
  cvode_integrator.cpp
  cvode_vector2.cpp
  closed_forms.cpp
  uehara_law.cpp
  scaling_law.cpp
)
add_library(gi::models ALIAS gi_models)
gi_expose_headers(gi_models models)
target_link_libraries(gi_models
  PRIVATE gi_warnings
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared)

