// The Hertz–Mindlin law of contact_law.hpp over a batch of sphere–sphere contacts at once.
//
// The scalar law is a long chain of dependent operations (three square roots and two divisions
// per contact), so one contact at a time the core mostly waits. Here the inputs of up to
// kContactBatch contacts are staged in arrays (structure of arrays), the law runs over them as
// one branch-free loop the compiler vectorizes (both sides of every branch computed, the right
// one selected), and the results come back in the same arrays.
//
// Each lane performs the same IEEE operations in the same order as hertz_mindlin() does for
// one contact (no fused multiply–add: this unit is compiled without contraction), so the
// results are bit-identical to the scalar law whatever the vector width the CPU offers or where
// a batch is cut (tests/dem/contact_batch_test.cpp checks this on random contacts).
#pragma once

#include <cstddef>

namespace gi::dem {

inline constexpr std::size_t kContactBatch = 64;

// One batch: inputs, and outputs written over them where marked.
struct alignas(64) ContactBatch {
  // Geometry: d = x_a − x_b, |d|², radii.
  double dx[kContactBatch], dy[kContactBatch], dz[kContactBatch], d2[kContactBatch];
  double ra[kContactBatch], rb[kContactBatch];
  // Kinematics: v_a − v_b, and both spins.
  double dvx[kContactBatch], dvy[kContactBatch], dvz[kContactBatch];
  double wax[kContactBatch], way[kContactBatch], waz[kContactBatch];
  double wbx[kContactBatch], wby[kContactBatch], wbz[kContactBatch];
  // Contact constants (ContactConstants).
  double kn[kContactBatch], eta[kContactBatch], kt[kContactBatch], mu[kContactBatch];
  // The tangential spring: in, and out (rotated, grown, truncated when sliding).
  double sx[kContactBatch], sy[kContactBatch], sz[kContactBatch];
  // Outputs: force on a (normal + tangential), n × F_t, F_n ≥ 0, overlap ξ.
  double fx[kContactBatch], fy[kContactBatch], fz[kContactBatch];
  double cx[kContactBatch], cy[kContactBatch], cz[kContactBatch];
  double normal[kContactBatch], xi[kContactBatch];
};

// Computes contacts [0, count) of the batch (count ≤ kContactBatch); every contact must touch
// (d2 < (ra + rb)²). friction = false leaves the springs alone and n × F_t zero, as the scalar
// law does; damping_in_spring as there.
void hertz_mindlin_batch(ContactBatch& b, std::size_t count, double dt, bool friction,
                         bool damping_in_spring);

}  // namespace gi::dem
