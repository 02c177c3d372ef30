#include "models/velocity_drag.hpp"

namespace gi::models {

int VelocityDrag::region_at(double z) const {
  int region = 0;
  while (region + 1 < region_count() && z >= region_start(region + 1)) ++region;
  return region;
}

}  // namespace gi::models
