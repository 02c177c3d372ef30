// Compiled with -ffp-contract=off -fno-math-errno (dem/CMakeLists.txt): no fused multiply–add,
// so every lane rounds as the scalar law does, and square roots that may vectorize.
#include "dem/contact_batch.hpp"

#include <cmath>

namespace gi::dem {

namespace {

// The operations of hertz_mindlin() (contact_law.hpp) and of the pair loop's relative velocity
// (engine.cpp), term by term and in the same order; each branch there is a select here.
template <bool Friction, bool DampingInSpring>
[[gnu::always_inline]] inline void batch_loop(ContactBatch& b, std::size_t count, double dt) {
#pragma omp simd
  for (std::size_t i = 0; i < count; ++i) {
    const double dist = std::sqrt(b.d2[i]);
    const double inv = 1.0 / dist;
    const double nx = b.dx[i] * inv, ny = b.dy[i] * inv, nz = b.dz[i] * inv;
    const double xi = (b.ra[i] + b.rb[i]) - dist;
    const double half = 0.5 * xi;
    const double la = b.ra[i] - half, lb = b.rb[i] - half;
    const double ux = b.wax[i] * la + b.wbx[i] * lb;
    const double uy = b.way[i] * la + b.wby[i] * lb;
    const double uz = b.waz[i] * la + b.wbz[i] * lb;
    const double vrx = b.dvx[i] - (uy * nz - uz * ny);
    const double vry = b.dvy[i] - (uz * nx - ux * nz);
    const double vrz = b.dvz[i] - (ux * ny - uy * nx);

    const double r = std::sqrt(xi);
    const double q = std::sqrt(r);
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double fn = b.kn[i] * xi * r - b.eta[i] * q * vn;
    const double normal = fn > 0.0 ? fn : 0.0;
    b.xi[i] = xi;
    b.normal[i] = normal;
    if constexpr (!Friction) {
      b.fx[i] = nx * normal, b.fy[i] = ny * normal, b.fz[i] = nz * normal;
      b.cx[i] = 0.0, b.cy[i] = 0.0, b.cz[i] = 0.0;
    } else {
      const double vtx = vrx - nx * vn, vty = vry - ny * vn, vtz = vrz - nz * vn;
      double sx = b.sx[i], sy = b.sy[i], sz = b.sz[i];
      const double sn = sx * nx + sy * ny + sz * nz;
      {  // into the tangent plane, length kept (where sn ≠ 0); dropped if none is left
        const double before = sx * sx + sy * sy + sz * sz;
        const double left = before - sn * sn;
        const double px = sx - nx * sn, py = sy - ny * sn, pz = sz - nz * sn;
        const double eps = sn * sn / before;
        const double series = 1.0 + eps * (0.5 + 0.375 * eps);
        const double exact = std::sqrt(before / left);
        const double scale = left > 1e-20 * before ? (eps < 1e-4 ? series : exact) : 0.0;
        const bool turn = sn != 0.0;
        sx = turn ? px * scale : sx;
        sy = turn ? py * scale : sy;
        sz = turn ? pz * scale : sz;
      }
      sx += vtx * dt, sy += vty * dt, sz += vtz * dt;
      const double kt = b.kt[i] * r;
      const double damp = b.eta[i] * q;
      double ftx = -(sx * kt) - vtx * damp;
      double fty = -(sy * kt) - vty * damp;
      double ftz = -(sz * kt) - vtz * damp;
      const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
      const double limit = b.mu[i] * normal;
      const bool slide = ft2 > limit * limit;
      const double cap = ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0;
      const double gx = ftx * cap, gy = fty * cap, gz = ftz * cap;
      const double back = -1.0 / kt;
      double tx, ty, tz;
      if constexpr (DampingInSpring) {
        tx = (gx + vtx * damp) * back, ty = (gy + vty * damp) * back, tz = (gz + vtz * damp) * back;
      } else {
        tx = gx * back, ty = gy * back, tz = gz * back;
      }
      ftx = slide ? gx : ftx, fty = slide ? gy : fty, ftz = slide ? gz : ftz;
      b.sx[i] = slide ? tx : sx, b.sy[i] = slide ? ty : sy, b.sz[i] = slide ? tz : sz;
      b.fx[i] = nx * normal + ftx, b.fy[i] = ny * normal + fty, b.fz[i] = nz * normal + ftz;
      b.cx[i] = ny * ftz - nz * fty;
      b.cy[i] = nz * ftx - nx * ftz;
      b.cz[i] = nx * fty - ny * ftx;
    }
  }
}

}  // namespace

// One clone per instruction set, picked at load time: the same bits from each (see header).
[[gnu::target_clones("avx512f", "avx2", "default")]] void hertz_mindlin_batch(
    ContactBatch& b, std::size_t count, double dt, bool friction, bool damping_in_spring) {
  if (!friction)
    batch_loop<false, false>(b, count, dt);
  else if (damping_in_spring)
    batch_loop<true, true>(b, count, dt);
  else
    batch_loop<true, false>(b, count, dt);
}

}  // namespace gi::dem
