#pragma once
// The Poncelet law integrated in time with SUNDIALS CVODE (Adams or BDF), with dense output.
//
// State y = (z, v). Root functions stop the integration exactly where the physics changes:
//   v = 0 going down     -> the projectile is at rest (f is a resistance: it stays there);
//   z = start of the next h region -> CVodeReInit there and continue with the new h, so the
//                            discontinuity is never stepped across;
//   z = z_max            -> the user's depth bound; t_max is CVODE's stop time.
// One integrator owns its CVODE memory and is reused across calls (CVodeReInit), which is
// what calibration needs. SUNDIALS types stay inside the .cpp (pimpl).

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "models/poncelet_model.hpp"

namespace gi::models {

enum class CvodeMethod { adams, bdf };

struct CvodeOptions {
  CvodeMethod method = CvodeMethod::adams;
  double rel_tol = 1e-8;
  double depth_abs_tol = 0.0;  // m; 0 = rel_tol × 1 mm
  double speed_abs_tol = 0.0;  // m/s; 0 = rel_tol × 1 mm/s
  long max_steps = 1000000;    // per call; exceeding it is an error, never a hang
  std::vector<std::string> validate() const;
};

// z(t), v(t) and the resisting force F(t) = f(z) + h v|v| sampled at requested times.
// After the stop F is the weight m g the bed then carries.
struct Trajectory {
  std::vector<double> time, depth, speed, force;
};

class CvodeIntegrator {
 public:
  explicit CvodeIntegrator(CvodeOptions options = {});
  ~CvodeIntegrator();
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // Integrates from (z, v) = (0, v0) at t = 0 until the stop or a limit. When `samples` is
  // given, `times` (non-decreasing, >= 0) are filled in it by CVODE's dense output.
  // Throws std::invalid_argument for bad input, std::runtime_error when CVODE fails.
  ImpactResult integrate(const PonceletModel& model, double v0, const SolveLimits& limits = {},
                         std::span<const double> times = {}, Trajectory* samples = nullptr);

  const CvodeOptions& options() const { return options_; }

 private:
  struct Impl;
  CvodeOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gi::models
