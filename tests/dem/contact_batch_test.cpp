// The batched contact law against the scalar one: the same bits, contact by contact, over random
// contacts that take every branch (sticking and sliding, springs in and out of the tangent
// plane, zero springs, zero tangential speed), with and without friction, and LAMMPS's
// truncation. Batches are cut at odd sizes so that vector remainders are exercised too.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "dem/contact_batch.hpp"
#include "dem/contact_law.hpp"

namespace gi::dem {
namespace {

struct Case {
  Vec3 d, dv, wa, wb, shear;
  double ra, rb;
  ContactConstants c;
};

std::vector<Case> random_cases(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  std::vector<Case> out;
  for (std::size_t i = 0; i < n; ++i) {
    Case k;
    k.ra = 1.6e-3 + 0.8e-3 * pos(rng);
    k.rb = i % 7 == 0 ? 2e-2 : 1.6e-3 + 0.8e-3 * pos(rng);  // some projectile contacts
    const Vec3 dir{u(rng), u(rng), u(rng)};
    const double len = norm(dir);
    const double overlap = (k.ra + k.rb) * 1e-4 * (0.01 + pos(rng));
    k.d = dir * ((k.ra + k.rb - overlap) / len);
    k.dv = Vec3{u(rng), u(rng), u(rng)} * (i % 5 == 0 ? 0.0 : 2.0);
    k.wa = Vec3{u(rng), u(rng), u(rng)} * 300.0;
    k.wb = Vec3{u(rng), u(rng), u(rng)} * 300.0;
    // Springs: none, lying in the tangent plane, with a normal part (the rotation branch,
    // small and large), or along the normal alone (nothing left to rotate: dropped), sized so
    // that both sticking and sliding occur.
    const double s = 1e-7 * pos(rng);
    switch (i % 5) {
      case 0:
        k.shear = {};
        break;
      case 1:
        k.shear = cross(k.d, Vec3{u(rng), u(rng), u(rng)}) * (s / len);
        break;
      case 2:
        k.shear = Vec3{u(rng), u(rng), u(rng)} * s;
        break;
      case 3:
        k.shear = (cross(k.d, Vec3{0, 0, 1}) * (1.0 / len) + k.d * (1e-3 / len)) * s;
        break;
      default:
        k.shear = k.d * (s / len);
    }
    k.c = {.kn = 1e10 * (0.5 + pos(rng)),
           .eta = 30.0 * pos(rng),
           .kt = 1e10 * pos(rng),
           .mu = i % 11 == 0 ? 0.0 : pos(rng)};
    out.push_back(k);
  }
  return out;
}

// The scalar path exactly as the engine's pair loop runs it.
ContactForce scalar(const Case& k, double dt, bool friction, bool lammps, Vec3& shear, double& xi) {
  const double dist = std::sqrt(norm2(k.d));
  const Vec3 nrm = k.d * (1.0 / dist);
  xi = (k.ra + k.rb) - dist;
  const double half = 0.5 * xi;
  const Vec3 vrel = k.dv - cross(k.wa * (k.ra - half) + k.wb * (k.rb - half), nrm);
  shear = k.shear;
  return hertz_mindlin(k.c, nrm, xi, vrel, dt, friction, shear, lammps);
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// The same bits, and finite (two NaNs of one payload would compare equal here).
void expect_same(const char* what, double batch, double reference, std::size_t i) {
  EXPECT_EQ(bits(batch), bits(reference))
      << what << " of contact " << i << ": " << batch << " against " << reference;
  EXPECT_TRUE(std::isfinite(reference)) << what << " of contact " << i << ": " << reference;
}

void check(bool friction, bool lammps) {
  const auto cases = random_cases(1000, friction ? 7u : 8u);
  const double dt = 1.2e-7;
  std::size_t sliding = 0, sticking = 0;
  ContactBatch b;
  for (std::size_t start = 0, size = 1; start < cases.size(); start += size, size = size % 61 + 3) {
    const std::size_t n = std::min({size, kContactBatch, cases.size() - start});
    for (std::size_t i = 0; i < n; ++i) {
      const Case& k = cases[start + i];
      b.dx[i] = k.d.x, b.dy[i] = k.d.y, b.dz[i] = k.d.z, b.d2[i] = norm2(k.d);
      b.ra[i] = k.ra, b.rb[i] = k.rb;
      b.dvx[i] = k.dv.x, b.dvy[i] = k.dv.y, b.dvz[i] = k.dv.z;
      b.wax[i] = k.wa.x, b.way[i] = k.wa.y, b.waz[i] = k.wa.z;
      b.wbx[i] = k.wb.x, b.wby[i] = k.wb.y, b.wbz[i] = k.wb.z;
      b.kn[i] = k.c.kn, b.eta[i] = k.c.eta, b.kt[i] = k.c.kt, b.mu[i] = k.c.mu;
      b.sx[i] = k.shear.x, b.sy[i] = k.shear.y, b.sz[i] = k.shear.z;
    }
    hertz_mindlin_batch(b, n, dt, friction, lammps);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t id = start + i;
      Vec3 shear;
      double xi = 0.0;
      const ContactForce c = scalar(cases[id], dt, friction, lammps, shear, xi);
      (c.sliding ? sliding : sticking) += 1;
      expect_same("xi", b.xi[i], xi, id);
      expect_same("normal", b.normal[i], c.normal, id);
      expect_same("force.x", b.fx[i], c.force.x, id);
      expect_same("force.y", b.fy[i], c.force.y, id);
      expect_same("force.z", b.fz[i], c.force.z, id);
      expect_same("n×Ft.x", b.cx[i], c.n_cross_ft.x, id);
      expect_same("n×Ft.y", b.cy[i], c.n_cross_ft.y, id);
      expect_same("n×Ft.z", b.cz[i], c.n_cross_ft.z, id);
      expect_same("shear.x", b.sx[i], shear.x, id);
      expect_same("shear.y", b.sy[i], shear.y, id);
      expect_same("shear.z", b.sz[i], shear.z, id);
    }
  }
  if (friction) {  // the cases must reach both branches of the Coulomb cap
    EXPECT_GT(sliding, 100u);
    EXPECT_GT(sticking, 100u);
  }
}

TEST(ContactBatch, GivesTheScalarLawsBitsWithFriction) {
  check(true, false);
}
TEST(ContactBatch, GivesTheScalarLawsBitsWithLammpsTruncation) {
  check(true, true);
}
TEST(ContactBatch, GivesTheScalarLawsBitsWithoutFriction) {
  check(false, false);
}

}  // namespace
}  // namespace gi::dem
