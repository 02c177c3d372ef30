#include "src/dem_run/output.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "generated/version.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run {

namespace h5 = io::hdf5;

namespace {

std::vector<double> flatten(const std::vector<dem::Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), {x.x, x.y, x.z});
  return out;
}

}  // namespace

std::string impact_name(double v0) {
  std::string s = fmt::format("{:g}", v0);
  for (char& c : s)
    if (c == '.') c = 'p';
  return "impact-v" + s;
}

void write_impact(const std::string& path, const ImpactResult& r, const Scene& scene,
                  const ImpactFileInfo& info) {
  h5::write_file(path, [&](const h5::Handle& file) {
    h5::write_attribute(file, "mass", r.mass);
    h5::write_attribute(file, "diameter", r.diameter);
    h5::write_attribute(file, "v0", r.v0);
    h5::write_attribute(file, "g", r.gravity);
    h5::write_attribute(file, "depth", r.depth);
    h5::write_attribute(file, "t_stop", r.t_stop);
    if (r.t_halt >= 0.0) {  // only when it halted: no placeholder value
      h5::write_attribute(file, "t_halt", r.t_halt);
      h5::write_attribute(file, "depth_halt", r.depth_halt);
    }
    h5::write_attribute(file, "ended", r.ended);
    h5::write_attribute(file, "engine", r.engine);
    h5::write_attribute(file, "dt", r.dt);
    h5::write_attribute(file, "dt_mode", r.dt_mode);
    h5::write_attribute(file, "dt_min", r.dt_min);
    h5::write_attribute(file, "dt_max", r.dt_max);
    h5::write_attribute(file, "steps", static_cast<double>(r.steps));
    h5::write_attribute(file, "wall_seconds", r.wall_seconds);
    h5::write_attribute(file, "particles", static_cast<double>(r.particles));
    h5::write_attribute(file, "seed", static_cast<double>(scene.seed));
    h5::write_attribute(file, "scene", scene.text);
    h5::write_attribute(file, "scene_source", scene.source);
    h5::write_attribute(file, "profile", scene.profile.empty() ? "none" : scene.profile);
    h5::write_attribute(file, "softening", scene.impact_softening(r.v0));
    h5::write_attribute(file, "code_version", gi::version);
    h5::write_attribute(file, "bed", info.bed);
    h5::write_attribute(file, "bed_height", info.bed_height);
    if (r.contact_height >= 0.0 && info.bed_height > 0.0)
      h5::write_attribute(file, "contact_above_surface", r.contact_height - info.bed_height);
    h5::write_attribute(file, "packing_fraction", info.packing_fraction);
    h5::write_attribute(file, "force_window", scene.output.force_window);
    auto trace = h5::create_group(file, "trace");
    h5::write_vector(trace, "t", r.t);
    h5::write_vector(trace, "z", r.z);
    h5::write_vector(trace, "v", r.v);
    h5::write_vector(trace, "F", r.F);
    h5::write_vector(trace, "F_avg", r.F_avg);
    h5::write_vector(trace, "contacts", r.contacts);
    if (!r.snapshots.empty()) {
      auto snaps = h5::create_group(file, "snapshots");
      for (std::size_t k = 0; k < r.snapshots.size(); ++k) {
        const Snapshot& s = r.snapshots[k];
        auto g = h5::create_group(snaps, std::to_string(k));
        h5::write_attribute(g, "time", s.time);
        std::vector<dem::Vec3> x, v;
        std::vector<double> rad, asleep(s.asleep.begin(), s.asleep.end());
        for (const auto& p : s.particles)
          x.push_back(p.position), v.push_back(p.velocity), rad.push_back(p.radius);
        h5::write_matrix(g, "position", flatten(x), x.size(), 3);
        h5::write_matrix(g, "velocity", flatten(v), v.size(), 3);
        h5::write_matrix(g, "force", flatten(s.forces), s.forces.size(), 3);
        h5::write_vector(g, "radius", rad);
        h5::write_vector(g, "asleep", asleep);
        std::vector<dem::Vec3> a, b;
        std::vector<double> fn;
        for (const auto& c : s.contacts)
          a.push_back(c.xa), b.push_back(c.xb), fn.push_back(c.normal_force);
        auto cg = h5::create_group(g, "contacts");
        h5::write_matrix(cg, "a", flatten(a), a.size(), 3);
        h5::write_matrix(cg, "b", flatten(b), b.size(), 3);
        h5::write_vector(cg, "normal_force", fn);
      }
    }
  });
}

std::vector<std::string> write_snapshot_vtk(const std::string& stem, const ImpactResult& r) {
  std::vector<std::string> paths;
  for (std::size_t k = 0; k < r.snapshots.size(); ++k) {
    const Snapshot& s = r.snapshots[k];
    const std::string pp = stem + "-particles-" + std::to_string(k) + ".vtk";
    io::AtomicFile pf(pp);
    std::ostream& o = pf.stream();
    o.precision(9);
    const std::size_t n = s.particles.size();
    o << "# vtk DataFile Version 3.0\ngranimpact particles t = " << s.time
      << " s\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
    for (const auto& p : s.particles)
      o << p.position.x << ' ' << p.position.y << ' ' << p.position.z << '\n';
    o << "VERTICES " << n << ' ' << 2 * n << '\n';
    for (std::size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
    o << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (const auto& p : s.particles) o << p.radius << '\n';
    o << "SCALARS asleep int 1\nLOOKUP_TABLE default\n";
    for (auto a : s.asleep) o << static_cast<int>(a) << '\n';
    o << "VECTORS velocity double\n";
    for (const auto& p : s.particles)
      o << p.velocity.x << ' ' << p.velocity.y << ' ' << p.velocity.z << '\n';
    o << "VECTORS force double\n";
    for (const auto& f : s.forces) o << f.x << ' ' << f.y << ' ' << f.z << '\n';
    pf.commit();
    paths.push_back(pp);

    const std::string cp = stem + "-contacts-" + std::to_string(k) + ".vtk";
    io::AtomicFile cf(cp);
    std::ostream& c = cf.stream();
    c.precision(9);
    const std::size_t m = s.contacts.size();
    double fmax = 0.0;
    for (const auto& ct : s.contacts) fmax = std::max(fmax, ct.normal_force);
    c << "# vtk DataFile Version 3.0\ngranimpact contact network (slab through the axis) t = "
      << s.time << " s\nASCII\nDATASET POLYDATA\nPOINTS " << 2 * m << " double\n";
    for (const auto& ct : s.contacts)
      c << ct.xa.x << ' ' << ct.xa.y << ' ' << ct.xa.z << '\n'
        << ct.xb.x << ' ' << ct.xb.y << ' ' << ct.xb.z << '\n';
    c << "LINES " << m << ' ' << 3 * m << '\n';
    for (std::size_t i = 0; i < m; ++i) c << "2 " << 2 * i << ' ' << 2 * i + 1 << '\n';
    c << "CELL_DATA " << m << "\nSCALARS normal_force double 1\nLOOKUP_TABLE default\n";
    for (const auto& ct : s.contacts) c << ct.normal_force << '\n';
    c << "SCALARS normal_force_relative double 1\nLOOKUP_TABLE default\n";
    for (const auto& ct : s.contacts) c << (fmax > 0.0 ? ct.normal_force / fmax : 0.0) << '\n';
    cf.commit();
    paths.push_back(cp);
  }
  return paths;
}

ParticleRun run_particles(const Scene& scene, int threads) {
  std::vector<dem::ParticleSpec> ps;
  for (const auto& p : scene.particles) ps.push_back(p.spec);
  dem::EngineSettings s = scene.engine_settings(scene.particles_expected_speed(), threads);
  s.sleep.enabled = false;  // verification scenes integrate everything
  dem::Engine e(scene.material_table(), scene.walls(), ps, s);
  ParticleRun run;
  run.dt = e.dt();
  run.energy_start = e.energies().total();
  for (std::uint32_t id = 0; id < scene.particles.size(); ++id)
    if (scene.particles[id].track) run.tracks.push_back({id, {}, {}, {}, {}, {}});
  const long per_sample = std::max(1L, std::lround(scene.output.trace_interval / e.dt()));
  auto sample = [&] {
    for (Track& t : run.tracks) {
      t.t.push_back(e.time());
      const dem::Vec3 x = e.position(t.id), v = e.velocity(t.id), w = e.spin(t.id),
                      f = e.contact_force(t.id);
      t.position.insert(t.position.end(), {x.x, x.y, x.z});
      t.velocity.insert(t.velocity.end(), {v.x, v.y, v.z});
      t.spin.insert(t.spin.end(), {w.x, w.y, w.z});
      t.force.insert(t.force.end(), {f.x, f.y, f.z});
    }
  };
  sample();
  for (long k = 1; e.time() < scene.run.t_max; ++k) {
    if (s.adaptive_dt)
      e.advance_to(static_cast<double>(k) * scene.output.trace_interval);
    else
      e.run(per_sample);
    sample();
  }
  run.steps = e.steps();
  run.energy_end = e.energies().total();
  return run;
}

void write_tracks(const std::string& path, const ParticleRun& run, const Scene& scene) {
  h5::write_file(path, [&](const h5::Handle& file) {
    h5::write_attribute(file, "dt", run.dt);
    h5::write_attribute(file, "steps", static_cast<double>(run.steps));
    if (run.engine == "dem_run") {  // LAMMPS's energies are not read back
      h5::write_attribute(file, "energy_start", run.energy_start);
      h5::write_attribute(file, "energy_end", run.energy_end);
    }
    h5::write_attribute(file, "engine", run.engine);
    h5::write_attribute(file, "scene", scene.text);
    h5::write_attribute(file, "code_version", gi::version);
    auto tracks = h5::create_group(file, "tracks");
    for (const Track& t : run.tracks) {
      auto g = h5::create_group(tracks, std::to_string(t.id));
      h5::write_vector(g, "t", t.t);
      h5::write_matrix(g, "position", t.position, t.t.size(), 3);
      h5::write_matrix(g, "velocity", t.velocity, t.t.size(), 3);
      h5::write_matrix(g, "spin", t.spin, t.t.size(), 3);
      h5::write_matrix(g, "force", t.force, t.t.size(), 3);
    }
  });
}

}  // namespace gi::dem_run
