#include "src/dem_run/bed.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <sstream>
#include <unordered_map>

#include "generated/version.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/bed_text.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run {

namespace {

constexpr double kGravity = 9.81;

double mean_volume(double dmin, double dmax) {
  // Mean of (π/6) d³ for d uniform in [dmin, dmax].
  if (dmax - dmin < 1e-15) return std::numbers::pi / 6.0 * dmin * dmin * dmin;
  return std::numbers::pi / 6.0 * (std::pow(dmax, 4) - std::pow(dmin, 4)) / (4.0 * (dmax - dmin));
}

// A hash grid of sphere indices for overlap and inclusion tests.
class Grid {
 public:
  explicit Grid(double cell) : cell_(cell) {}
  void add(const dem::Vec3& x, std::uint32_t id) { cells_[key(x)].push_back(id); }
  template <class F>
  void near(const dem::Vec3& x, F&& visit) const {
    const long cx = index(x.x), cy = index(x.y), cz = index(x.z);
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (std::uint32_t id : it->second) visit(id);
        }
  }

 private:
  long index(double c) const { return static_cast<long>(std::floor(c / cell_)); }
  static std::uint64_t pack(long x, long y, long z) {
    return (static_cast<std::uint64_t>(x & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(z & 0x1FFFFF);
  }
  std::uint64_t key(const dem::Vec3& x) const { return pack(index(x.x), index(x.y), index(x.z)); }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

// Mean kinetic energy per grain (translation + rotation) over all but the most energetic
// 0.1 % of the grains. Nothing in Hertz–Mindlin resists rolling, so a few spheres on the pile's
// surface roll on for tens of milliseconds (measured: 11–17 of 800 grains carried the energy of
// the small bed's last 70 ms); left in, a handful of them decide when 10^5 grains are at rest.
// Below 1000 grains nothing is left out.
double kinetic_per_grain(const dem::Engine& e, const Scene& scene) {
  const auto specs = e.particle_specs();
  std::vector<double> k(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& g = specs[i];
    const double m = scene.materials[g.material].density * std::numbers::pi / 6.0 * 8.0 * g.radius *
                     g.radius * g.radius;
    const double inertia = 0.4 * m * g.radius * g.radius;
    k[i] = 0.5 * m * dem::norm2(g.velocity) + 0.5 * inertia * dem::norm2(g.spin);
  }
  const std::size_t trim = specs.size() / 1000;
  if (trim > 0)
    std::nth_element(k.begin(), k.begin() + std::ptrdiff_t(trim), k.end(), std::greater<>());
  double sum = 0.0;
  for (std::size_t i = trim; i < k.size(); ++i) sum += k[i];
  return k.size() > trim ? sum / static_cast<double>(k.size() - trim) : 0.0;
}

}  // namespace

std::vector<dem::ParticleSpec> insert_grains(const Scene& scene) {
  const BedSpec& b = scene.bed;
  const double lx = scene.box_x, ly = scene.box_y;
  const double vmean = mean_volume(b.diameter_min, b.diameter_max);
  long n = b.grains;
  if (n == 0)
    n = static_cast<long>(std::lround(0.58 * lx * ly * b.height / vmean));  // random close packing
  // A loose column (packing fraction 0.3) to insert into; grown if insertion gets stuck.
  double top = n * vmean / (0.3 * lx * ly);
  std::mt19937_64 rng(scene.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<dem::ParticleSpec> out;
  out.reserve(static_cast<std::size_t>(n));
  Grid grid(b.diameter_max);
  while (static_cast<long>(out.size()) < n) {
    const double radius = 0.5 * (b.diameter_min + (b.diameter_max - b.diameter_min) * unit(rng));
    bool placed = false;
    for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
      const dem::Vec3 x{radius + (lx - 2 * radius) * unit(rng),
                        radius + (ly - 2 * radius) * unit(rng),
                        radius + (top - 2 * radius) * unit(rng)};
      bool free = true;
      grid.near(x, [&](std::uint32_t j) {
        const double reach = radius + out[j].radius;
        if (free && dem::norm2(x - out[j].position) < reach * reach) free = false;
      });
      if (!free) continue;
      grid.add(x, static_cast<std::uint32_t>(out.size()));
      out.push_back({x, {}, {}, radius, scene.bed_material, true});
      placed = true;
    }
    if (!placed) top *= 1.1;
  }
  return out;
}

BedStats measure_bed(const Scene& scene, const std::vector<dem::ParticleSpec>& grains) {
  BedStats st;
  st.grains = grains.size();
  double dmax = 0.0;
  for (const auto& g : grains) dmax = std::max(dmax, 2.0 * g.radius);
  const double lx = scene.box_x, ly = scene.box_y;

  // Height: mean over interior columns of the highest grain top.
  const double col = 2.0 * dmax;
  const int nx = std::max(1, static_cast<int>((lx - 2.0 * dmax) / col));
  const int ny = std::max(1, static_cast<int>((ly - 2.0 * dmax) / col));
  std::vector<double> tops(static_cast<std::size_t>(nx * ny), -1.0);
  for (const auto& g : grains) {
    const int i = static_cast<int>(std::floor((g.position.x - dmax) / col));
    const int j = static_cast<int>(std::floor((g.position.y - dmax) / col));
    if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
    double& t = tops[static_cast<std::size_t>(j * nx + i)];
    t = std::max(t, g.position.z + g.radius);
  }
  double sum = 0.0;
  int count = 0;
  for (double t : tops)
    if (t >= 0.0) sum += t, ++count;
  st.height = count ? sum / count : 0.0;

  // Packing fraction in the core, by Monte Carlo.
  st.core[0] = 2 * dmax, st.core[1] = lx - 2 * dmax, st.core[2] = 2 * dmax,
  st.core[3] = ly - 2 * dmax;
  st.core[4] = 2 * dmax, st.core[5] = st.height - 2 * dmax;
  const bool core_ok =
      st.core[1] > st.core[0] && st.core[3] > st.core[2] && st.core[5] > st.core[4];
  Grid grid(dmax);
  for (std::size_t k = 0; k < grains.size(); ++k)
    grid.add(grains[k].position, static_cast<std::uint32_t>(k));
  if (core_ok) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const long samples = 400000;
    long inside = 0;
    for (long s = 0; s < samples; ++s) {
      const dem::Vec3 p{st.core[0] + (st.core[1] - st.core[0]) * unit(rng),
                        st.core[2] + (st.core[3] - st.core[2]) * unit(rng),
                        st.core[4] + (st.core[5] - st.core[4]) * unit(rng)};
      bool in = false;
      grid.near(p, [&](std::uint32_t j) {
        if (!in && dem::norm2(p - grains[j].position) < grains[j].radius * grains[j].radius)
          in = true;
      });
      inside += in;
    }
    st.packing_fraction = static_cast<double>(inside) / samples;
    st.packing_fraction_error =
        std::sqrt(st.packing_fraction * (1.0 - st.packing_fraction) / samples);
  }

  // Coordination of core grains: grain–grain contacts (overlap > 0).
  std::vector<int> contacts(grains.size(), 0);
  for (std::size_t k = 0; k < grains.size(); ++k)
    grid.near(grains[k].position, [&](std::uint32_t j) {
      if (j <= k) return;
      const double reach = grains[k].radius + grains[j].radius;
      if (dem::norm2(grains[k].position - grains[j].position) < reach * reach)
        ++contacts[k], ++contacts[j];
    });
  long in_core = 0, total = 0;
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const dem::Vec3& x = grains[k].position;
    if (!core_ok || x.x < st.core[0] || x.x > st.core[1] || x.y < st.core[2] || x.y > st.core[3] ||
        x.z < st.core[4] || x.z > st.core[5])
      continue;
    if (static_cast<std::size_t>(contacts[k]) >= st.coordination.size())
      st.coordination.resize(contacts[k] + 1, 0);
    ++st.coordination[contacts[k]];
    ++in_core;
    total += contacts[k];
  }
  st.coordination_mean = in_core ? static_cast<double>(total) / in_core : 0.0;
  return st;
}

Bed prepare_bed(const Scene& scene, int threads, const Progress& progress) {
  const BedSpec& b = scene.bed;
  Bed bed;
  bed.origin = "prepared";
  bed.softening = b.softening;
  bed.deposition_restitution = b.restitution;
  std::vector<dem::ParticleSpec> grains = insert_grains(scene);
  double top = 0.0, mass = 0.0;
  for (const auto& g : grains) top = std::max(top, g.position.z + g.radius);
  const double dmean = 0.5 * (b.diameter_min + b.diameter_max);
  const dem::Material& bm = scene.materials[scene.bed_material];
  mass = bm.density * std::numbers::pi / 6.0 * dmean * dmean * dmean;
  const double rest = b.rest_energy * mass * kGravity * dmean;
  if (progress) {
    std::ostringstream m;
    m << "bed: inserted " << grains.size() << " grains up to z = " << top * 1e3 << " mm";
    progress(m.str());
  }

  // Deposition at E / softening; then the stiffness is restored in steps of at most 4x, each
  // relaxed to rest (a jump of 100x at once would release the softened overlaps' energy).
  dem::EngineSettings s;
  s.threads = threads;
  s.min_particles_per_thread = scene.run.min_particles_per_thread;
  s.expected_speed = std::max(0.5, std::sqrt(2.0 * kGravity * top));
  s.steps_per_contact = b.steps_per_contact;
  s.sleep = scene.sleep;
  // Settled layers stop costing while the rest still falls (bed.sleep). On the paper bed the
  // bookkeeping costs more than it saves: 16.8 min against 12.7 min (docs/benchmarks.md).
  s.sleep.enabled = b.sleep;
  auto scaled = [&](double factor) {
    std::vector<dem::Material> m = scene.materials;
    for (auto& x : m) {
      x.youngs_modulus /= factor;
      if (b.restitution > 0.0) x.restitution = b.restitution;
    }
    return dem::MaterialTable(std::move(m));
  };
  double factor = b.softening;
  dem::Engine e(scaled(factor), scene.walls(), grains, s);
  auto relax = [&](double max_time, double min_time, const std::string& phase) {
    const double t0 = e.time();
    const long chunk = std::max(1L, static_cast<long>(1e-3 / e.dt()));
    double ke = 0.0;
    while (true) {
      e.run(chunk);
      ke = kinetic_per_grain(e, scene);
      if (progress) {
        std::ostringstream m;
        m << "bed: " << phase << ", t = " << (e.time() - t0) * 1e3
          << " ms, kinetic energy per grain " << ke << " J (at rest below " << rest << " J), awake "
          << e.awake_count() << "/" << e.size();
        progress(m.str());
      }
      if (e.time() - t0 >= min_time && ke < rest) return true;
      if (e.time() - t0 >= max_time) return false;
    }
  };
  const double fall = std::sqrt(2.0 * top / kGravity);
  const std::string deposition = "deposition" + std::string(factor > 1.0 ? " (softened)" : "");
  if (b.relax_damping > 0.0) {
    // Free fall of the column undamped, then a background drag until at rest: the residual
    // ringing of a settled pile dies in a few 1/γ instead of hundreds of milliseconds; a static
    // bed does not depend on a drag, which is off again before the bed is written.
    relax(fall, fall, deposition);
    e.set_viscous_damping(b.relax_damping);
    bed.at_rest = relax(std::max(0.0, b.settle_time_max - fall), 0.0, deposition + ", damped");
  } else {
    bed.at_rest = relax(b.settle_time_max, fall, deposition);
  }
  while (bed.at_rest && factor > 1.0) {
    factor = std::max(1.0, factor / 4.0);
    dem::MaterialTable table = scaled(factor);
    const double dt = scene.run.dt > 0.0 && factor == 1.0
                          ? scene.run.dt
                          : dem::Engine::automatic_time_step(table, scene.walls(), grains,
                                                             s.expected_speed, s.steps_per_contact);
    e.set_materials(std::move(table), dt);
    // Each 4x step releases the softened overlaps' excess energy as a breathing of the whole
    // column (period ~6 ms on the paper bed) that the relax drag (100/s) takes ~20 ms to damp;
    // a drag near critical for it damps it in a few ms.
    if (b.stiffening_damping > 0.0) e.set_viscous_damping(b.stiffening_damping);
    std::ostringstream phase;
    phase << "stiffening to E/" << factor;
    bed.at_rest = relax(std::max(0.02, 0.25 * b.settle_time_max), 1e-3, phase.str());
  }
  if (bed.at_rest && b.softening > 1.0 && b.stiffening_damping > b.relax_damping) {
    // Under a strong drag a pile that still creeps can move slowly enough to pass the energy
    // test (its speed is the unbalanced force over m γ): the bed must also pass it for 2 ms under
    // the deposition's own drag. (Not without any drag: with no rolling resistance a few surface
    // grains then roll on for tens of ms, measured on the small bed.)
    e.set_viscous_damping(b.relax_damping);
    bed.at_rest =
        relax(std::max(0.02, 0.25 * b.settle_time_max), 2e-3, "at rest at the relax drag");
  }
  bed.settle_time = e.time();
  bed.relax_damping = b.relax_damping;
  bed.stiffening_damping = b.softening > 1.0 ? b.stiffening_damping : 0.0;
  if (!bed.at_rest) {
    std::ostringstream m;
    m << "the bed is not at rest after " << e.time() << " s (kinetic energy per grain still above "
      << rest << " J at E/" << factor << "); raise bed.settle_time_max or bed.rest_energy";
    throw io::InputError(scene.source, "bed.settle_time_max", std::to_string(b.settle_time_max),
                         m.str());
  }
  grains = e.particle_specs();
  for (auto& g : grains) g.velocity = {}, g.spin = {};
  bed.grains = std::move(grains);
  bed.springs = e.springs();
  bed.has_springs = true;
  bed.stats = measure_bed(scene, bed.grains);
  return bed;
}

Bed import_bed_text(const Scene& scene, const std::string& path) {
  Bed bed;
  bed.origin = "imported from " + path;
  for (const auto& g : io::read_bed_text(path))
    bed.grains.push_back({{g.x, g.y, g.z}, {}, {}, g.radius, scene.bed_material, true});
  check_particles(scene, bed.grains, path, "grain");
  bed.stats = measure_bed(scene, bed.grains);
  return bed;
}

std::string bed_key(const Scene& scene) {
  std::ostringstream k;
  k.precision(17);
  for (const auto& m : scene.materials)
    k << m.name << ':' << m.density << ',' << m.youngs_modulus << ',' << m.poisson_ratio << ','
      << m.friction << ',' << m.restitution << ';';
  const BedSpec& b = scene.bed;
  k << "box:" << scene.box_x << ',' << scene.box_y << ',' << scene.container_material
    << ";bed:" << b.material << ',' << b.diameter_min << ',' << b.diameter_max << ',' << b.grains
    << ',' << b.height << ',' << b.file << ',' << b.settle_time_max << ',' << b.rest_energy << ','
    << b.softening << ',' << b.restitution << ',' << b.steps_per_contact << ',' << b.relax_damping
    << ',' << b.stiffening_damping << ";seed:" << scene.seed;
  if (!b.sleep) k << ";bed-sleep:off";  // only when off: the keys of beds written before match
  return k.str();
}

void write_bed(const std::string& path, const Bed& bed, const Scene& scene) {
  namespace h5 = io::hdf5;
  h5::write_file(path, [&](const h5::Handle& file) {
    {
      const std::size_t n = bed.grains.size();
      std::vector<double> x(3 * n), r(n);
      std::vector<std::int64_t> mat(n);
      for (std::size_t k = 0; k < n; ++k) {
        x[3 * k] = bed.grains[k].position.x, x[3 * k + 1] = bed.grains[k].position.y,
              x[3 * k + 2] = bed.grains[k].position.z;
        r[k] = bed.grains[k].radius;
        mat[k] = bed.grains[k].material;
      }
      auto g = h5::create_group(file, "grains");
      h5::write_matrix(g, "position", x, n, 3);
      h5::write_vector(g, "radius", r);
      h5::write_int_vector(g, "material", mat);
      if (bed.has_springs) {
        const std::size_t ns = bed.springs.size();
        std::vector<std::int64_t> a(ns), partner(ns);
        std::vector<double> shear(3 * ns);
        for (std::size_t k = 0; k < ns; ++k) {
          const auto& c = bed.springs[k];
          a[k] = c.a, partner[k] = c.partner;
          shear[3 * k] = c.shear.x, shear[3 * k + 1] = c.shear.y, shear[3 * k + 2] = c.shear.z;
        }
        auto c = h5::create_group(file, "springs");
        h5::write_int_vector(c, "grain", a);
        h5::write_int_vector(c, "partner", partner);
        h5::write_matrix(c, "shear", shear, ns, 3);
        h5::write_attribute(c, "note",
                            "tangential (Mindlin) spring of each contact at rest, in m, as seen "
                            "from `grain`; partner: a grain index, or -1 - wall index (walls: "
                            "floor, x=0, x=box_x, y=0, y=box_y)");
      }
      std::vector<std::int64_t> hist(bed.stats.coordination.begin(), bed.stats.coordination.end());
      if (hist.empty()) hist.push_back(0);
      h5::write_int_vector(file, "coordination_histogram", hist);
      h5::write_attribute(file, "grains", static_cast<double>(n));
      h5::write_attribute(file, "height", bed.stats.height);
      h5::write_attribute(file, "packing_fraction", bed.stats.packing_fraction);
      h5::write_attribute(file, "packing_fraction_error", bed.stats.packing_fraction_error);
      h5::write_attribute(file, "coordination_mean", bed.stats.coordination_mean);
      h5::write_attribute(file, "box_x", scene.box_x);
      h5::write_attribute(file, "box_y", scene.box_y);
      h5::write_attribute(file, "settle_time", bed.settle_time);
      h5::write_attribute(file, "softening", bed.softening);
      h5::write_attribute(
          file, "softening_note",
          bed.softening > 1.0
              ? "deposited with Young's moduli divided by softening, then relaxed at full stiffness"
              : "deposited at full stiffness");
      h5::write_attribute(file, "deposition_restitution", bed.deposition_restitution);
      h5::write_attribute(file, "relax_damping", bed.relax_damping);
      h5::write_attribute(file, "stiffening_damping", bed.stiffening_damping);
      h5::write_attribute(file, "deposition_note",
                          bed.deposition_restitution > 0.0
                              ? "every contact had this restitution coefficient during deposition "
                                "and re-stiffening; the bed is static, so the impact's own "
                                "restitution applies from its first step"
                              : "deposited with the scene's restitution coefficients");
      h5::write_attribute(file, "origin", bed.origin);
      h5::write_attribute(file, "seed", static_cast<double>(scene.seed));
      h5::write_attribute(file, "bed_key", bed_key(scene));
      h5::write_attribute(file, "scene", scene.text);
      h5::write_attribute(file, "code_version", gi::version);
      h5::write_attribute(file, "surface_definition",
                          "mean over interior columns 2 d_max wide of the highest grain top z + r");
    }
  });
}

Bed read_bed(const std::string& path) {
  namespace h5 = io::hdf5;
  auto file = h5::open_read(path);
  if (!file)
    throw io::InputError(path + ": cannot open as HDF5 (expected a bed written by dem_run)");
  Bed bed;
  try {
    std::size_t rows = 0, cols = 0;
    const auto x = h5::read_matrix(file, "grains/position", rows, cols);
    const auto r = h5::read_vector(file, "grains/radius");
    const auto m = h5::read_int_vector(file, "grains/material");
    if (cols != 3 || r.size() != rows || m.size() != rows)
      throw io::InputError(path, "grains", "",
                           "expected position (N x 3), radius (N) and material (N)");
    for (std::size_t k = 0; k < rows; ++k) {
      if (m[k] < 0 || m[k] > 1000000)
        throw io::InputError(path, "grains/material", std::to_string(m[k]),
                             "expected (grain " + std::to_string(k) + ") a material index >= 0");
      bed.grains.push_back(
          {{x[3 * k], x[3 * k + 1], x[3 * k + 2]}, {}, {}, r[k], static_cast<int>(m[k]), true});
    }
    bed.stats.grains = rows;
    // Every number that the tool prints or writes again must be one.
    auto number = [&](const char* name) {
      const double value = h5::read_double_attribute(file, name);
      if (!(std::abs(value) <= 1e6))
        throw io::InputError(path, name, (std::ostringstream() << value).str(),
                             "expected a finite number of magnitude at most 1e6");
      return value;
    };
    bed.stats.height = number("height");
    bed.stats.packing_fraction = number("packing_fraction");
    bed.stats.packing_fraction_error = number("packing_fraction_error");
    bed.stats.coordination_mean = number("coordination_mean");
    for (auto c : h5::read_int_vector(file, "coordination_histogram"))
      bed.stats.coordination.push_back(c);
    bed.settle_time = number("settle_time");
    bed.softening = number("softening");
    bed.deposition_restitution = number("deposition_restitution");
    bed.relax_damping = number("relax_damping");
    bed.stiffening_damping =
        h5::has_attribute(file, "stiffening_damping") ? number("stiffening_damping") : 0.0;
    bed.origin = h5::read_string_attribute(file, "origin");
    bed.has_springs = h5::exists(file, "springs");
    if (bed.has_springs) {
      const auto a = h5::read_int_vector(file, "springs/grain");
      const auto partner = h5::read_int_vector(file, "springs/partner");
      std::size_t srows = 0, scols = 0;
      const auto shear = h5::read_matrix(file, "springs/shear", srows, scols);
      if (partner.size() != a.size() || srows != a.size() || (srows > 0 && scols != 3))
        throw io::InputError(path, "springs", "",
                             "expected grain (N), partner (N) and shear (N x 3)");
      for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k] < 0 || a[k] >= static_cast<std::int64_t>(rows))
          throw io::InputError(path, "springs/grain", std::to_string(a[k]),
                               "expected (record " + std::to_string(k) + ") a grain index in [0, " +
                                   std::to_string(rows) + ")");
        if (partner[k] >= static_cast<std::int64_t>(rows) || partner[k] < -kContainerWalls)
          throw io::InputError(path, "springs/partner", std::to_string(partner[k]),
                               "expected (record " + std::to_string(k) + ") a grain index in [0, " +
                                   std::to_string(rows) + ") or a wall, -1 to -" +
                                   std::to_string(kContainerWalls));
        if (partner[k] >= 0) {  // a spring belongs to a touching pair (10 % slack)
          const auto i = static_cast<std::size_t>(a[k]), j = static_cast<std::size_t>(partner[k]);
          const double dx = x[3 * i] - x[3 * j], dy = x[3 * i + 1] - x[3 * j + 1],
                       dz = x[3 * i + 2] - x[3 * j + 2];
          if (!(std::sqrt(dx * dx + dy * dy + dz * dz) < 1.1 * (r[i] + r[j])))
            throw io::InputError(path, "springs/partner", std::to_string(partner[k]),
                                 "expected (record " + std::to_string(k) +
                                     ") a grain touching grain " + std::to_string(a[k]) +
                                     "; the springs do not belong to these positions");
        }
        // A tangential spring is stretched by a fraction of the grain's size, never more.
        const double stretch =
            std::sqrt(shear[3 * k] * shear[3 * k] + shear[3 * k + 1] * shear[3 * k + 1] +
                      shear[3 * k + 2] * shear[3 * k + 2]);
        if (!(stretch <= r[static_cast<std::size_t>(a[k])]))
          throw io::InputError(path, "springs/shear", (std::ostringstream() << stretch).str(),
                               "expected (record " + std::to_string(k) +
                                   ") a spring stretched by less than its grain's radius (m)");
        bed.springs.push_back({static_cast<std::uint32_t>(a[k]),
                               partner[k],
                               {shear[3 * k], shear[3 * k + 1], shear[3 * k + 2]}});
      }
    }
  } catch (const io::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw io::InputError(path, "", "", std::string("not a dem_run bed file: ") + e.what());
  }
  return bed;
}

FoundBed find_bed(const Scene& scene, const std::string& given, const std::filesystem::path& dir) {
  const std::string file = given.empty() ? scene.bed.file : given;
  if (!file.empty()) {
    const bool hdf5 = file.ends_with(".h5") || file.ends_with(".hdf5");
    if (!hdf5) return {import_bed_text(scene, file), file, false};
    Bed bed = read_bed(file);
    check_particles(scene, bed.grains, file, "grain");
    return {std::move(bed), file, false};
  }
  const std::string path = (dir / "bed.h5").string();
  if (std::filesystem::exists(path)) {
    auto h5 = io::hdf5::open_read(path);
    // A bed written before the contact springs were stored is prepared again: it would not
    // start at rest.
    if (h5 && io::hdf5::has_attribute(h5, "bed_key") &&
        io::hdf5::read_string_attribute(h5, "bed_key") == bed_key(scene) &&
        io::hdf5::exists(h5, "springs"))
      return {read_bed(path), path, true};
  }
  return {std::nullopt, path, false};
}

}  // namespace gi::dem_run
