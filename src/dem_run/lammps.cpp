#include "src/dem_run/lammps.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dem/engine.hpp"
#include "dem/impact_setup.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run::lammps {

namespace fs = std::filesystem;
constexpr double kGravity = 9.81;

double tsuji_polynomial(double e) {
  return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) + 27.467 * std::pow(e, 4) -
         18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
}

double restitution_argument_for(double alpha) {
  double lo = 0.0, hi = 1.1;  // the polynomial falls from 1.27 at 0 to below zero by 1.1
  if (!(alpha <= tsuji_polynomial(lo)))
    throw std::invalid_argument(
        fmt::format("damping coefficient {} is beyond LAMMPS's tsuji range (at most {} at e = 0)",
                    alpha, tsuji_polynomial(lo)));
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_polynomial(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

// With ν = 0 LAMMPS's E* is E/2 for pairs (E/(2(1 − ν²))) and for walls (this version's
// E/(2(1 − ν))) alike, and an explicit Mindlin stiffness k_t (instead of NULL, whose wall form
// differs between LAMMPS versions) is used as k_t·a, a = √(R ξ): so E = 2E* and k_t = 8G* give
// exactly our k_n = (4/3)E*√R and k_t √ξ = 8G*√(R ξ).
HertzArguments solve_arguments(const dem::PairMaterial& p) {
  HertzArguments a;
  a.youngs_modulus = 2.0 * p.effective_modulus;
  a.poisson_ratio = 0.0;
  a.tangential_stiffness = 8.0 * p.effective_shear_modulus;
  a.restitution = restitution_argument_for(p.damping);
  a.friction = p.friction;
  return a;
}

std::string coefficients(const HertzArguments& a) {
  return fmt::format(
      "hertz/material {:.17g} {:.17g} {:.17g} tangential mindlin {:.17g} 1.0 {:.17g} damping "
      "tsuji limit_damping",
      a.youngs_modulus, a.restitution, a.poisson_ratio, a.tangential_stiffness, a.friction);
}

struct Atom {
  dem::ParticleSpec spec;
  int type = 1;  // LAMMPS type: material index + 1
};

double box_top(const std::vector<Atom>& atoms) {
  double top = 0.0;
  for (const Atom& a : atoms) top = std::max(top, a.spec.position.z + a.spec.radius);
  return top;
}

struct Box {
  double xlo, xhi, ylo, yhi, zlo, zhi;
};

void write_data(const std::string& path, const std::vector<Atom>& atoms, int types, const Box& b,
                const dem::MaterialTable& table) {
  io::AtomicFile file(path);
  std::ostream& o = file.stream();
  o << "LAMMPS data file written by dem_run\n\n"
    << atoms.size() << " atoms\n"
    << types << " atom types\n\n";
  o << fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n",
                   b.xlo, b.xhi, b.ylo, b.yhi, b.zlo, b.zhi);
  o << "Atoms # sphere\n\n";
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    const Atom& a = atoms[k];
    o << fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", k + 1, a.type,
                     2.0 * a.spec.radius, table.material(a.spec.material).density,
                     a.spec.position.x, a.spec.position.y, a.spec.position.z);
  }
  o << "\nVelocities\n\n";
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    const dem::ParticleSpec& p = atoms[k].spec;
    o << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", k + 1, p.velocity.x,
                     p.velocity.y, p.velocity.z, p.spin.x, p.spin.y, p.spin.z);
  }
  file.commit();
}

void write_text(const std::string& path, const std::string& text) {
  io::AtomicFile file(path);
  file.stream() << text;
  file.commit();
}

// Everything up to the run: units, the data, the contact law per type pair, walls, integrator.
std::string preamble(const Scene& scene, const std::string& data, const dem::MaterialTable& table,
                     double dt, double skin) {
  std::ostringstream in;
  const int types = table.count();
  in << "# written by dem_run for the scene " << scene.name << " (" << scene.source
     << "); docs/lammps.md maps each line to the scene\n"
     << "units si\natom_style sphere\natom_modify map array\nboundary f f fm\nnewton off\n"
     << "comm_modify vel yes\n"
     << "read_data " << fs::path(data).filename().string() << "\n\n"
     << "pair_style granular\n";
  for (int a = 0; a < types; ++a)
    for (int b = a; b < types; ++b)
      in << "pair_coeff " << a + 1 << ' ' << b + 1 << ' '
         << coefficients(pair_arguments(table.pair(a, b))) << '\n';
  in << fmt::format("neighbor {:.17g} bin\nneigh_modify delay 0 every 1 check yes\n\n", skin);
  in << "\nfix integrate all nve/sphere\n"
     << fmt::format("fix gravity all gravity {:.17g} vector 0 0 -1\n", kGravity)
     << fmt::format("timestep {:.17g}\n", dt);
  return in.str();
}

// Walls: one fix per wall orientation and particle type (a fix takes one set of coefficients).
// They are defined after the `run 0` that prints the first sample: this LAMMPS's wall/gran turns
// its restitution argument into Tsuji's α again at every init, so it must see exactly one (the
// first real run's; the chunks after it skip init with `pre no`).
std::string wall_fixes(const Scene& scene, const dem::MaterialTable& table) {
  std::ostringstream in;
  const int types = table.count();
  // Walls: one fix per wall orientation and particle type (a fix takes one set of coefficients).
  const auto walls = scene.walls();
  if (!walls.empty()) {
    for (int t = 0; t < types; ++t) {
      in << "group type" << t + 1 << " type " << t + 1 << '\n';
      const std::string c = coefficients(wall_arguments(table.pair(walls[0].material, t)));
      in << "fix floor" << t + 1 << " type" << t + 1 << " wall/gran granular " << c
         << " zplane 0 NULL\n";
      in << "fix sidex" << t + 1 << " type" << t + 1 << " wall/gran granular " << c
         << fmt::format(" xplane 0 {:.17g}\n", scene.box_x);
      in << "fix sidey" << t + 1 << " type" << t + 1 << " wall/gran granular " << c
         << fmt::format(" yplane 0 {:.17g}\n", scene.box_y);
    }
  }
  return in.str();
}

// The walls' materials all equal the container's (Scene::walls); LAMMPS needs one per fix.
void check_walls(const Scene& scene) {
  for (const auto& w : scene.walls())
    if (w.material != scene.container_material)
      throw std::invalid_argument("walls of different materials are not mapped to LAMMPS");
}

// The deck's files in `dir`: <name>.data, in.<name>, log.<name> and <name><output_suffix>.
Deck new_deck(const Scene& scene, const std::string& dir, const std::string& name,
              const std::string& output_suffix) {
  check_walls(scene);
  io::make_output_directory(dir, "");
  Deck d;
  d.directory = dir;
  d.data = (fs::path(dir) / (name + ".data")).string();
  d.input = (fs::path(dir) / ("in." + name)).string();
  d.output = (fs::path(dir) / (name + output_suffix)).string();
  d.log = (fs::path(dir) / ("log." + name)).string();
  return d;
}

}  // namespace

HertzArguments pair_arguments(const dem::PairMaterial& p) {
  return solve_arguments(p);
}
HertzArguments wall_arguments(const dem::PairMaterial& p) {
  return solve_arguments(p);
}

Deck write_impact_deck(const Scene& scene, const std::vector<dem::ParticleSpec>& grains, double v0,
                       const std::string& dir, const std::string& name) {
  Deck d = new_deck(scene, dir, name, ".trace");

  // The same start as run_impact: the projectile at the bed's centre, at first contact.
  std::vector<dem::ParticleSpec> ps = grains;
  const std::uint32_t proj =
      dem::add_projectile(ps, 0.5 * scene.box_x, 0.5 * scene.box_y, 0.5 * scene.projectile.diameter,
                          scene.projectile_material, v0, 0.0);
  const dem::MaterialTable table = scene.impact_material_table(v0);
  // The same step and skin as run_impact's engine.
  const dem::Engine probe(table, scene.walls(), ps, scene.engine_settings(v0, 1));
  d.dt = probe.dt();
  d.projectile = static_cast<long>(proj) + 1;
  d.z0 = ps[proj].position.z;
  d.mass = probe.mass(proj);

  std::vector<Atom> atoms;
  for (const auto& p : ps) atoms.push_back({p, p.material + 1});
  const double zhi = box_top(atoms) + scene.projectile.diameter;
  write_data(d.data, atoms, table.count(), {0.0, scene.box_x, 0.0, scene.box_y, 0.0, zhi}, table);

  const long per_sample = std::max(1L, std::lround(scene.output.trace_interval / d.dt));
  // Runs in chunks of a quarter of the hold; stops after five chunks in a row slow at every step
  // and touching at their end (so that the stop rule, applied afterwards to the whole trace as in
  // run_impact, holds) or at t_max.
  const long chunk =
      std::max(per_sample, std::lround(0.25 * scene.run.hold / d.dt / per_sample) * per_sample);
  const long p = d.projectile;
  std::ostringstream in;
  in << preamble(scene, d.data, table, d.dt, probe.skin());
  in << "\n# the projectile (atom " << p << "): depth, speed (down), contact force (up), contacts\n"
     << fmt::format("variable t equal time\nvariable z equal z[{}]\nvariable vz equal vz[{}]\n", p,
                    p)
     << fmt::format("variable fc equal fz[{}]+mass[{}]*{:.17g}\n", p, p, kGravity)
     << "compute pcontacts all contact/atom\n"
     << fmt::format("variable nc equal c_pcontacts[{}]\n", p)
     // the fraction of a chunk's steps at which the projectile was not slow: 0 = slow throughout
     // (no contact force stands for no contact: the contact count costs a neighbour loop)
     << fmt::format("variable fast equal \"abs(v_vz) >= {:.17g} || v_fc <= 0\"\n",
                    scene.run.stop_ratio * v0)
     << fmt::format("fix fast all ave/time 1 {} {} v_fast\n", chunk, chunk)
     << "variable slow equal \"f_fast == 0 && v_nc > 0\"\n"
     // thermo output (at every run's last step) evaluates the per-atom compute in v_nc, which
     // keeps it current for the checks between chunks
     << "thermo_style custom step time v_z v_vz v_fc v_nc cpuremain\n"
     << fmt::format("thermo {}\n", std::max(1L, 20 * chunk)) << "run 0 post no\n"
     << "print \"${t} ${z} ${vz} ${fc} ${nc}\" file " << fs::path(d.output).filename().string()
     << " screen no\n"
     << wall_fixes(scene, table)
     << fmt::format(
            "fix trace all print {} \"${{t}} ${{z}} ${{vz}} ${{fc}} ${{nc}}\" append {} "
            "screen no\n",
            per_sample, fs::path(d.output).filename().string())
     << "variable quiet equal 0\n"
     << fmt::format("run {} post no\n", chunk)  // with setup: the print fix is new
     << "label chunk\n"
     << "if \"${slow} == 1\" then \"variable quiet equal $(v_quiet+1)\" else \"variable quiet "
        "equal 0\"\n"
     << "if \"${quiet} >= 5\" then \"jump SELF done\"\n"
     << fmt::format("if \"${{t}} < {:.17g}\" then \"run {} pre no post no\" \"jump SELF chunk\"\n",
                    scene.run.t_max - per_sample * d.dt, chunk)  // (within a sample of t_max: done)
     << "label done\n";
  write_text(d.input, in.str());
  return d;
}

Deck write_particles_deck(const Scene& scene, const std::string& dir, const std::string& name) {
  Deck d = new_deck(scene, dir, name, ".tracks");
  std::vector<dem::ParticleSpec> ps;
  for (const auto& p : scene.particles) ps.push_back(p.spec);
  const dem::MaterialTable table = scene.material_table();
  // The same step as run_particles.
  const dem::Engine probe(table, scene.walls(), ps,
                          scene.engine_settings(scene.particles_expected_speed(), 1));
  d.dt = probe.dt();
  std::vector<Atom> atoms;
  double lo = 0.0, hi = 0.0, xlo = 0.0, xhi = scene.box_x, ylo = 0.0, yhi = scene.box_y;
  for (const auto& p : ps) {
    atoms.push_back({p, p.material + 1});
    lo = std::min(lo, p.position.z - 4 * p.radius), hi = std::max(hi, p.position.z + 4 * p.radius);
    if (scene.walls().empty()) {
      xlo = std::min(xlo, p.position.x - 4 * p.radius),
      xhi = std::max(xhi, p.position.x + 4 * p.radius);
      ylo = std::min(ylo, p.position.y - 4 * p.radius),
      yhi = std::max(yhi, p.position.y + 4 * p.radius);
    }
  }
  if (!scene.walls().empty()) lo = 0.0;
  write_data(d.data, atoms, table.count(), {xlo, xhi, ylo, yhi, lo, hi + 1.0}, table);
  std::ostringstream in;
  in << preamble(scene, d.data, table, d.dt, probe.skin());
  std::string line = "${t}";
  in << "variable t equal time\n";
  for (const char* w : {"omegax", "omegay", "omegaz"})
    in << "compute " << w << " all property/atom " << w << '\n';
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    if (!scene.particles[k].track) continue;
    const long id = static_cast<long>(k) + 1;
    d.tracked.push_back(id);
    for (const char* q : {"x", "y", "z", "vx", "vy", "vz", "c_omegax", "c_omegay", "c_omegaz"}) {
      const std::string name = fmt::format("{}{}", q[0] == 'c' ? q + 2 : q, id);
      in << fmt::format("variable {} equal {}[{}]\n", name, q, id);
      line += fmt::format(" ${{{}}}", name);
    }
    for (const char* q : {"fx", "fy", "fz"}) {
      const std::string g = q[1] == 'z' ? fmt::format("+mass[{}]*{:.17g}", id, kGravity) : "";
      in << fmt::format("variable {}{} equal {}[{}]{}\n", q, id, q, id, g);
      line += fmt::format(" ${{{}{}}}", q, id);
    }
  }
  const long per_sample = std::max(1L, std::lround(scene.output.trace_interval / d.dt));
  const std::string out = fs::path(d.output).filename().string();
  std::string thermo = "thermo_style custom step time";  // keeps the spin computes current
  for (std::size_t at = line.find("${"); at != std::string::npos; at = line.find("${", at + 2))
    thermo += " v_" + line.substr(at + 2, line.find('}', at) - at - 2);
  in << thermo << "\n";
  const long steps = std::lround(std::ceil(scene.run.t_max / d.dt / per_sample)) * per_sample;
  in << "run 0 post no\n"
     << "print \"" << line << "\" file " << out << " screen no\n"
     << wall_fixes(scene, table) << "fix tracks all print " << per_sample << " \"" << line
     << "\" append " << out << " screen no\n"
     << "run " << steps << '\n';
  write_text(d.input, in.str());
  return d;
}

std::string find_lmp() {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "lmp";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

std::string command_line(const Deck& deck, const std::string& lmp, int ranks) {
  const std::string in = fs::path(deck.input).filename().string();
  const std::string log = fs::path(deck.log).filename().string();
  std::string mpi;
  if (ranks > 1) mpi = fmt::format("mpirun -np {} ", ranks);
  return fmt::format("cd '{}' && {}'{}' -in {} -log {} -screen none", deck.directory, mpi, lmp, in,
                     log);
}

void run(const Deck& deck, const std::string& lmp, int ranks) {
  // Open MPI refuses to start as root unless told that this is meant.
  if (::geteuid() == 0) {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  }
  const std::string cmd = command_line(deck, lmp, ranks) + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0) {
    std::string last;
    std::ifstream log(deck.log);
    for (std::string line; std::getline(log, line);)
      if (line.rfind("ERROR", 0) == 0) last = line;
    throw std::runtime_error(fmt::format("LAMMPS failed ({}): {}; see {}", cmd,
                                         last.empty() ? "no ERROR line" : last, deck.log));
  }
}

namespace {

std::vector<std::vector<double>> read_columns(const std::string& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot open LAMMPS's output (did the run finish?)");
  std::vector<std::vector<double>> rows;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::vector<double> row;
    double x = 0.0;
    while (s >> x) row.push_back(x);
    if (row.size() != columns ||
        !std::all_of(row.begin(), row.end(), [](double v) { return std::isfinite(v); }))
      throw io::InputError(path, "line " + std::to_string(number), line,
                           fmt::format("expected {} finite numbers", columns));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw io::InputError(path, "", "", "no samples (did the run finish?)");
  return rows;
}

}  // namespace

ImpactResult read_impact(const Deck& deck, const Scene& scene, double v0) {
  const auto rows = read_columns(deck.output, 5);
  ImpactResult r;
  r.engine = "lammps";
  r.v0 = v0, r.mass = deck.mass, r.diameter = scene.projectile.diameter, r.dt = deck.dt;
  const double t0 = rows.front()[0];
  double below_since = -1.0, t_halt = -1.0;
  const double threshold = scene.run.stop_ratio * v0;
  r.ended = "t_max";
  for (const auto& row : rows) {
    const double t = row[0] - t0;
    if (!r.t.empty() && !(t > r.t.back())) continue;  // a chunk boundary printed twice
    r.t.push_back(t);
    r.z.push_back(deck.z0 - row[1]);
    r.v.push_back(-row[2]);
    r.F.push_back(row[3]);
    r.contacts.push_back(row[4]);
    if (t >= scene.run.t_max) break;  // the last chunk may run past t_max: as run_impact, stop
    const std::string end = end_reached(t, std::abs(r.v.back()), r.contacts.back(), threshold,
                                        scene.run, below_since, t_halt);
    if (!end.empty()) {  // as run_impact: the trace ends there
      r.ended = end;
      r.t_stop = end == "rest" ? below_since : t_halt;
      break;
    }
  }
  if (r.ended == "t_max") r.t_stop = r.t.back();
  set_depth_at_stop(r);
  set_halt(r, threshold);
  r.F_avg = time_average(r.t, r.F, scene.output.force_window);
  r.steps = std::lround(r.t.back() / deck.dt);
  return r;
}

ParticleRun read_particles(const Deck& deck, const Scene& scene) {
  const auto rows = read_columns(deck.output, 1 + 12 * deck.tracked.size());
  ParticleRun run;
  run.engine = "lammps";
  run.dt = deck.dt;
  for (long id : deck.tracked)
    run.tracks.push_back({static_cast<std::uint32_t>(id - 1), {}, {}, {}, {}, {}});
  for (const auto& row : rows) {
    if (!run.tracks.empty() && !run.tracks[0].t.empty() && !(row[0] > run.tracks[0].t.back()))
      continue;
    for (std::size_t k = 0; k < run.tracks.size(); ++k) {
      Track& t = run.tracks[k];
      const double* c = &row[1 + 12 * k];
      t.t.push_back(row[0]);
      t.position.insert(t.position.end(), c, c + 3);
      t.velocity.insert(t.velocity.end(), c + 3, c + 6);
      t.spin.insert(t.spin.end(), c + 6, c + 9);
      t.force.insert(t.force.end(), c + 9, c + 12);
    }
  }
  run.steps = std::lround(scene.run.t_max / deck.dt);
  return run;
}

}  // namespace gi::dem_run::lammps
