#include "src/dem_run/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "dem/time_step.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run {

namespace {

using io::InputError;

std::string show(const toml::node& n) {
  std::ostringstream out;
  if (auto s = n.as_string())
    out << '"' << s->get() << '"';
  else
    n.visit([&](auto&& v) { out << v; });
  return out.str();
}

// Reads one table, remembering which keys were read so that the rest can be rejected.
class Reader {
 public:
  Reader(const toml::table& table, std::string prefix, const std::string& source)
      : table_(table), prefix_(std::move(prefix)), source_(source) {}

  std::string key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  bool has(const std::string& k) {
    used_.insert(k);
    return table_.contains(k);
  }
  const toml::node& node(const std::string& k) {
    used_.insert(k);
    const toml::node* n = table_.get(k);
    if (!n) throw InputError(source_, key(k), "", "missing; expected a value");
    return *n;
  }

  // No key takes inf or nan: every number is finite (a range check may then bound it further).
  double number(const std::string& k) {
    const toml::node& n = node(k);
    if (auto v = n.value<double>(); v && (n.is_floating_point() || n.is_integer())) {
      if (!std::isfinite(*v))
        throw InputError(source_, key(k), show(n), "expected a finite number");
      return *v;
    }
    throw InputError(source_, key(k), show(n), "expected a number");
  }
  // A number in [lower, upper] (unit for the message).
  double bounded(const std::string& k, double fallback, double lower, double upper,
                 const std::string& unit) {
    if (!has(k)) return fallback;
    const double v = number(k);
    if (!(v >= lower && v <= upper)) {
      std::ostringstream expected;
      expected << "expected a value in [" << lower << ", " << upper << "] " << unit;
      throw InputError(source_, key(k), show(*table_.get(k)), expected.str());
    }
    return v;
  }
  double number(const std::string& k, double fallback) { return has(k) ? number(k) : fallback; }
  double positive(const std::string& k, const std::string& unit) {
    const double v = number(k);
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(source_, key(k), show(*table_.get(k)),
                       "expected a positive number (" + unit + ")");
    return v;
  }
  double positive(const std::string& k, const std::string& unit, double fallback) {
    return has(k) ? positive(k, unit) : fallback;
  }
  // An integer in [min, max]: never truncated into the type that holds it.
  long integer(const std::string& k, long fallback, long min, long max) {
    if (!has(k)) return fallback;
    const toml::node& n = node(k);
    if (!n.is_integer()) throw InputError(source_, key(k), show(n), "expected an integer");
    const std::int64_t v = *n.value<std::int64_t>();
    if (v < min || v > max)
      throw InputError(
          source_, key(k), show(n),
          "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return static_cast<long>(v);
  }
  bool boolean(const std::string& k, bool fallback) {
    if (!has(k)) return fallback;
    const toml::node& n = node(k);
    if (!n.is_boolean()) throw InputError(source_, key(k), show(n), "expected true or false");
    return *n.value<bool>();
  }
  std::string string(const std::string& k, const std::string& fallback) {
    if (!has(k)) return fallback;
    const toml::node& n = node(k);
    if (!n.is_string()) throw InputError(source_, key(k), show(n), "expected a string");
    return *n.value<std::string>();
  }
  std::vector<double> numbers(const std::string& k, std::size_t count_or_zero) {
    const toml::node& n = node(k);
    const toml::array* a = n.as_array();
    std::string want = count_or_zero ? "an array of " + std::to_string(count_or_zero) + " numbers"
                                     : "an array of numbers";
    if (!a) throw InputError(source_, key(k), show(n), "expected " + want);
    std::vector<double> out;
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v || !(e.is_floating_point() || e.is_integer()))
        throw InputError(source_, key(k), show(n), "expected " + want);
      out.push_back(*v);
    }
    if (count_or_zero && out.size() != count_or_zero)
      throw InputError(source_, key(k), show(n), "expected " + want);
    return out;
  }
  const toml::table* subtable(const std::string& k) {
    if (!has(k)) return nullptr;
    const toml::node& n = node(k);
    if (!n.is_table())
      throw InputError(source_, key(k), show(n), "expected a table [" + key(k) + "]");
    return n.as_table();
  }
  // Rejects keys that were never read.
  void finish(const std::string& allowed) const {
    for (auto&& [k, v] : table_) {
      const std::string name(k.str());
      if (!used_.count(name))
        throw InputError(source_, key(name), show(v), "unknown key; expected one of: " + allowed);
    }
  }
  const std::string& source() const { return source_; }

 private:
  const toml::table& table_;
  std::string prefix_;
  const std::string& source_;
  std::set<std::string> used_;
};

void fail(const std::string& source, const std::string& key, double value,
          const std::string& expected) {
  std::ostringstream v;
  v << value;
  throw InputError(source, key, v.str(), expected);
}

void apply_override(toml::table& root, const std::string& item, const std::string& source) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(source, "--set", item,
                     "expected key.path=value, e.g. projectile.diameter=0.02");
  const std::string path = item.substr(0, eq), value = item.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    std::string quoted;
    for (char c : value)
      quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    parsed = toml::parse("v = \"" + quoted + "\"");
  }
  toml::table* t = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string segment =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (segment.empty())
      throw InputError(source, "--set", item, "expected key.path=value with non-empty keys");
    if (dot == std::string::npos) {
      t->insert_or_assign(segment, *parsed.get("v"));
      return;
    }
    if (!t->contains(segment)) t->insert(segment, toml::table{});
    toml::table* next = t->get(segment)->as_table();
    if (!next) throw InputError(source, "--set " + path, value, "'" + segment + "' is not a table");
    t = next;
    start = dot + 1;
  }
}

const char* kTop = "scene, materials, container, bed, projectile, run, sleep, output, particles";

}  // namespace

std::vector<dem::Wall> Scene::walls() const {
  if (explicit_particles() && box_x == 0.0) return {};
  const int m = container_material;
  return {{"floor", {0, 0, 0}, {0, 0, 1}, m},
          {"wall x=0", {0, 0, 0}, {1, 0, 0}, m},
          {"wall x=" + std::to_string(box_x), {box_x, 0, 0}, {-1, 0, 0}, m},
          {"wall y=0", {0, 0, 0}, {0, 1, 0}, m},
          {"wall y=" + std::to_string(box_y), {0, box_y, 0}, {0, -1, 0}, m}};
}

dem::MaterialTable Scene::material_table() const {
  return dem::MaterialTable(materials);
}

double Scene::impact_softening(double v0) const {
  if (!(run.softening_overlap > 0.0) || explicit_particles()) return run.softening;
  // Head-on collision of the projectile with a free grain at rest: the peak overlap grows as
  // s^(2/5) with the softening s (dem/time_step.hpp), so the largest s that keeps it at
  // run.softening_overlap of the grain's radius follows in closed form. Both ends of the size
  // range are tried (the fraction barely depends on the size) and the stricter one kept.
  const dem::MaterialTable table = material_table();
  const double E = table.pair(bed_material, projectile_material).effective_modulus;
  const double rp = 0.5 * projectile.diameter;
  const double mp = materials[projectile_material].density * std::numbers::pi / 6.0 *
                    projectile.diameter * projectile.diameter * projectile.diameter;
  double s = run.softening;
  for (double d : {bed.diameter_min, bed.diameter_max}) {
    if (!(d > 0.0)) continue;
    const double r = 0.5 * d;
    const double m = materials[bed_material].density * std::numbers::pi / 6.0 * d * d * d;
    const double overlap =
        dem::hertz_max_overlap(m * mp / (m + mp), r * rp / (r + rp), E, v0) / r;
    s = std::min(s, std::pow(run.softening_overlap / overlap, 2.5));
  }
  return std::max(1.0, s);
}

dem::MaterialTable Scene::impact_material_table(double v0) const {
  const double s = impact_softening(v0);
  auto soft = materials;
  for (auto& m : soft) m.youngs_modulus /= s;
  return dem::MaterialTable(soft);
}

const std::vector<RunProfile>& run_profiles() {
  static const std::vector<RunProfile> profiles = {
      {"fast",
       "E / 30 in the impact (less where a grain struck at v0 would overlap by more than 3 % of "
       "its radius), 10 steps per contact, 2 ms after a halt; its cost, its errors and where it "
       "does not hold (slow stops): docs/benchmarks.md, \"DEM work-precision\"",
       {"run.softening=30", "run.softening_overlap=0.03", "run.steps_per_contact=10",
        "run.after_halt=2e-3"}}};
  return profiles;
}

const RunProfile* find_run_profile(std::string_view name) {
  for (const auto& p : run_profiles())
    if (p.name == name) return &p;
  return nullptr;
}

void check_speeds(const std::vector<double>& speeds, const std::string& option) {
  for (double v0 : speeds)
    if (!(v0 > 0.0 && v0 <= kFastestImpact)) {
      std::ostringstream v;
      v << v0;
      throw InputError(option, "", v.str(), "expected impact speeds in (0, 1e3] m/s");
    }
}

int Scene::thread_count(int requested) const {
  if (requested > 0) return requested;
  if (run.threads > 0) return run.threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

dem::EngineSettings Scene::engine_settings(double expected_speed, int threads) const {
  dem::EngineSettings s;
  s.dt = run.dt;
  s.adaptive_dt = run.adaptive_dt;
  s.expected_speed = expected_speed;
  s.steps_per_contact = run.steps_per_contact;
  s.threads = threads;
  s.min_particles_per_thread = run.min_particles_per_thread;
  s.damping_in_spring = run.damping_in_spring;
  s.guard.max_overlap = run.max_overlap;
  s.sleep = sleep;
  return s;
}

double Scene::particles_expected_speed() const {
  double speed = 0.0;
  for (const auto& p : particles) speed = std::max(speed, 2.0 * dem::norm(p.spec.velocity));
  return std::max(speed, 0.1);
}

void check_particles(const Scene& scene, const std::vector<dem::ParticleSpec>& particles,
                     const std::string& source, const std::string& what) {
  if (particles.empty())
    throw InputError(source, "", "", "no " + what + "s; expected at least one");
  const bool boxed = scene.box_x > 0.0;
  auto where = [&](std::size_t k) { return what + " " + std::to_string(k); };
  auto place = [](const dem::ParticleSpec& p) {
    std::ostringstream v;
    v << "(" << p.position.x << ", " << p.position.y << ", " << p.position.z << ") radius "
      << p.radius;
    return v.str();
  };
  double largest = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& p = particles[k];
    const double r = p.radius;
    if (!(std::abs(p.position.x) <= 1e3 && std::abs(p.position.y) <= 1e3 &&
          std::abs(p.position.z) <= 1e3 && r >= 5e-7 && r <= 500.0 &&
          std::isfinite(norm(p.velocity)) && std::isfinite(norm(p.spin))))
      throw InputError(source, where(k), place(p),
                       "expected a position within 1e3 m of the origin, a radius in [5e-7, 500] m "
                       "(diameters as the scene's) and a finite velocity and spin");
    if (p.material < 0 || p.material >= static_cast<int>(scene.materials.size()))
      throw InputError(source, where(k) + " material", std::to_string(p.material),
                       "expected a material index in [0, " +
                           std::to_string(scene.materials.size()) + ") of the scene's materials");
    const double slack = 0.01 * r;
    if (boxed &&
        (p.position.x - r < -slack || p.position.y - r < -slack || p.position.z - r < -slack ||
         p.position.x + r > scene.box_x + slack || p.position.y + r > scene.box_y + slack))
      throw InputError(source, where(k), place(p),
                       "expected it inside the scene's container [0, " +
                           (std::ostringstream() << scene.box_x).str() + "] x [0, " +
                           (std::ostringstream() << scene.box_y).str() +
                           "] m above the floor z = 0 (overlapping a wall by at most 1% of the "
                           "radius)");
    largest = std::max(largest, r);
  }
  // Overlaps, through cells as wide as the largest diameter: a pair that touches lies in
  // neighbouring cells.
  const double cell = 2.0 * largest;
  auto index = [&](double x) { return static_cast<std::int64_t>(std::floor(x / cell)); };
  std::map<std::array<std::int64_t, 3>, std::vector<std::size_t>> cells;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& x = particles[k].position;
    cells[{index(x.x), index(x.y), index(x.z)}].push_back(k);
  }
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& a = particles[k];
    const std::array<std::int64_t, 3> c{index(a.position.x), index(a.position.y),
                                        index(a.position.z)};
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= k) continue;
            const auto& b = particles[j];
            const double overlap = a.radius + b.radius - norm(a.position - b.position);
            if (overlap > scene.run.max_overlap * std::min(a.radius, b.radius))
              throw InputError(source, where(k) + " and " + where(j), place(a) + ", " + place(b),
                               "expected them to overlap by at most run.max_overlap = " +
                                   (std::ostringstream() << scene.run.max_overlap).str() +
                                   " of the smaller radius");
          }
        }
  }
}

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source + ": line " + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
  for (const std::string& item : overrides) apply_override(root, item, source);

  Scene sc;
  sc.source = source;
  {
    std::ostringstream out;
    out << root;
    sc.text = out.str();
  }
  Reader top(root, "", source);
  // Every violation of the file at once, one line each (like Ceres' Options::IsValid): each
  // section is read on its own, and its first bad key is one line. Sections that later ones
  // depend on (the materials, the container) end the reading when they fail, so that no line
  // follows from another.
  io::Violations violations;
  auto& problems = violations.lines;
  auto section = [&](auto&& read) { violations.section(read); };
  auto stop_if_any = [&] { violations.throw_if_any(); };

  section([&] {
    if (const toml::table* t = top.subtable("scene")) {
      Reader r(*t, "scene", source);
      sc.name = r.string("name", "");
      sc.seed = static_cast<unsigned long>(r.integer("seed", 1, 0, std::int64_t{1} << 62));
      r.finish("name, seed");
    }
  });

  // Materials: [materials.<name>] tables.
  std::vector<std::string> names;
  const toml::table* mats = top.subtable("materials");
  if (!mats || mats->empty())
    throw InputError(source, "materials", "",
                     "missing; expected at least one [materials.<name>] table");
  for (auto&& [k, v] : *mats)
    section([&] {
      const std::string name(k.str());
      const std::string key = "materials." + name;
      if (!v.is_table()) throw InputError(source, key, show(v), "expected a table [" + key + "]");
      Reader r(*v.as_table(), key, source);
      dem::Material m;
      m.name = name;
      m.density = r.number("density");
      m.youngs_modulus = r.number("youngs_modulus");
      m.poisson_ratio = r.number("poisson_ratio");
      m.friction = r.number("friction");
      m.restitution = r.number("restitution");
      r.finish("density, youngs_modulus, poisson_ratio, friction, restitution");
      const auto bad = dem::material_problems(m);
      for (const auto& p : bad) {
        std::ostringstream value;
        value << p.value;
        problems.emplace_back(
            InputError(source, key + "." + p.key, value.str(), p.expected).what());
      }
      if (!bad.empty()) return;
      sc.materials.push_back(m);
      names.push_back(name);
    });
  const bool materials_ok = problems.empty();
  std::string all_names;
  for (const auto& n : names) all_names += (all_names.empty() ? "" : ", ") + n;
  auto material = [&](const std::string& key, const std::string& value) {
    const auto it = std::find(names.begin(), names.end(), value);
    if (it == names.end())
      throw InputError(source, key, "\"" + value + "\"",
                       "expected a material defined under [materials]: " + all_names);
    return static_cast<int>(it - names.begin());
  };

  section([&] {
    if (const toml::table* t = top.subtable("run")) {
      Reader r(*t, "run", source);
      if (r.has("dt")) {
        const toml::node& n = r.node("dt");
        const std::string word = n.is_string() ? *n.value<std::string>() : "";
        if (word == "auto" || word == "adaptive") {
          sc.run.dt = 0.0;
          sc.run.adaptive_dt = word == "adaptive";
        } else if (n.is_string()) {
          throw InputError(source, "run.dt", "\"" + word + "\"",
                           "expected \"auto\", \"adaptive\" or a positive time step (s)");
        } else {
          sc.run.dt = r.number("dt");
          sc.run.adaptive_dt = false;
          if (!(sc.run.dt >= 1e-11))  // shorter than the contact of two micron grains
            fail(source, "run.dt", sc.run.dt,
                 "expected \"auto\", \"adaptive\" or a time step >= 1e-11 s");
        }
      }
      sc.run.steps_per_contact =
          r.bounded("steps_per_contact", sc.run.steps_per_contact, 10.0, 1e5, "steps");
      if (sc.run.steps_per_contact < 10.0)
        fail(source, "run.steps_per_contact", sc.run.steps_per_contact,
             "expected at least 10 steps per contact");
      sc.run.t_max = r.bounded("t_max", sc.run.t_max, 1e-9, kLongestRun, "s");
      sc.run.stop_ratio = r.positive("stop_ratio", "of v0", sc.run.stop_ratio);
      if (sc.run.stop_ratio >= 1.0)
        fail(source, "run.stop_ratio", sc.run.stop_ratio, "expected a fraction of v0 in (0, 1)");
      sc.run.hold = r.bounded("hold", sc.run.hold, 0.0, kLongestRun, "s");
      sc.run.after_halt = r.bounded("after_halt", sc.run.after_halt, 0.0, kLongestRun, "s");
      if (!(sc.run.after_halt == 0.0 || sc.run.after_halt >= sc.run.hold)) {
        std::ostringstream hold;
        hold << sc.run.hold;
        fail(source, "run.after_halt", sc.run.after_halt,
             "expected 0 (off) or a time of at least run.hold (" + hold.str() +
                 " s), so that a halted ball can still come to rest");
      }
      sc.run.threads = static_cast<int>(r.integer("threads", 0, 0, 4096));
      sc.run.min_particles_per_thread =
          static_cast<int>(r.integer("min_particles_per_thread", 2000, 1, 1000000000));
      const std::string cap = r.string("coulomb_truncation", "spring");
      if (cap != "spring" && cap != "spring+damping")
        throw InputError(source, "run.coulomb_truncation", cap,
                         "expected \"spring\" (the spring alone holds mu F_n when sliding) or "
                         "\"spring+damping\" (LAMMPS's rule, for comparisons)");
      sc.run.damping_in_spring = cap == "spring+damping";
      sc.run.max_overlap = r.number("max_overlap", sc.run.max_overlap);
      if (!(sc.run.max_overlap >= 1e-3 && sc.run.max_overlap <= 0.5))
        fail(source, "run.max_overlap", sc.run.max_overlap,
             "expected a fraction of the smaller radius in [1e-3, 0.5] (Hertz's law assumes small "
             "overlaps)");
      sc.run.restore_springs = r.boolean("restore_springs", sc.run.restore_springs);
      sc.run.softening = r.bounded("softening", sc.run.softening, 1.0, 100.0, "(E divided by it)");
      sc.run.softening_overlap = r.number("softening_overlap", sc.run.softening_overlap);
      if (!(sc.run.softening_overlap == 0.0 ||
            (sc.run.softening_overlap >= 1e-3 && sc.run.softening_overlap < sc.run.max_overlap)))
        fail(source, "run.softening_overlap", sc.run.softening_overlap,
             "expected 0 (off) or a fraction of a grain's radius in [1e-3, run.max_overlap)");
      r.finish(
          "dt, steps_per_contact, t_max, stop_ratio, hold, after_halt, threads, "
          "min_particles_per_thread, "
          "coulomb_truncation, max_overlap, restore_springs, softening, softening_overlap");
    }
  });
  section([&] {
    {
      // Off by default for impacts: on s1 it moved t_stop by 41% (docs/benchmarks.md); bed
      // deposition sleeps unless bed.sleep = false.
      sc.sleep.enabled = false;
      if (const toml::table* t = top.subtable("sleep")) {
        Reader r(*t, "sleep", source);
        sc.sleep.enabled = r.boolean("enabled", false);
        sc.sleep.speed = r.positive("speed", "m/s", sc.sleep.speed);
        sc.sleep.force_ratio = r.positive("force_ratio", "of the weight", sc.sleep.force_ratio);
        sc.sleep.quiet_steps =
            static_cast<int>(r.integer("quiet_steps", sc.sleep.quiet_steps, 1, 1000000000));
        sc.sleep.wake_on_force = r.boolean("wake_on_force", sc.sleep.wake_on_force);
        r.finish("enabled, speed, force_ratio, quiet_steps, wake_on_force");
      }
    }
  });
  section([&] {
    if (const toml::table* t = top.subtable("output")) {
      Reader r(*t, "output", source);
      sc.output.directory = r.string("directory", sc.output.directory);
      sc.output.trace_interval =
          r.bounded("trace_interval", sc.output.trace_interval, 1e-12, kLongestRun, "s");
      if (sc.output.trace_interval > sc.run.t_max)
        fail(source, "output.trace_interval", sc.output.trace_interval,
             "expected at most run.t_max = " + (std::ostringstream() << sc.run.t_max).str() +
                 " s (a trace needs samples)");
      sc.output.force_window =
          r.bounded("force_window", sc.output.force_window, 1e-12, kLongestRun, "s");
      if (r.has("snapshots")) {
        sc.output.snapshots = r.numbers("snapshots", 0);
        if (sc.output.snapshots.size() > 10000)
          fail(source, "output.snapshots", double(sc.output.snapshots.size()),
               "expected at most 10000 snapshot times");
        for (double s : sc.output.snapshots)
          if (!(s >= 0.0))
            fail(source, "output.snapshots", s, "expected times >= 0 (s after first contact)");
        std::sort(sc.output.snapshots.begin(), sc.output.snapshots.end());
      }
      sc.output.slab_width = r.bounded("slab_width", 0.0, 0.0, 1e3, "m");
      r.finish("directory, trace_interval, force_window, snapshots, slab_width");
    }
  });

  if (!materials_ok) stop_if_any();  // the sections below name materials
  // Explicit particles ([[particles]]) or a bed with a projectile.
  section([&] {
    if (top.has("particles")) {
      const toml::node& n = top.node("particles");
      const toml::array* arr = n.as_array();
      if (!arr || !arr->is_array_of_tables() || arr->empty())
        throw InputError(source, "particles", show(n), "expected one or more [[particles]] tables");
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const std::string key = "particles[" + std::to_string(i) + "]";
        Reader r(*arr->get(i)->as_table(), key, source);
        ExplicitParticle p;
        auto vec = [&](const std::string& k, bool required) {
          if (!required && !r.has(k)) return dem::Vec3{};
          const auto v = r.numbers(k, 3);
          return dem::Vec3{v[0], v[1], v[2]};
        };
        p.spec.position = vec("position", true);
        p.spec.velocity = vec("velocity", false);
        p.spec.spin = vec("spin", false);
        p.spec.radius = r.positive("radius", "m");
        p.spec.material = material(key + ".material", r.string("material", names.front()));
        p.track = r.boolean("track", false);
        r.finish("position, velocity, spin, radius, material, track");
        sc.particles.push_back(p);
      }
    }
  });
  const std::size_t before_container = problems.size();
  section([&] {
    if (const toml::table* t = top.subtable("container")) {
      Reader r(*t, "container", source);
      const auto size = r.numbers("size", 2);
      sc.box_x = size[0], sc.box_y = size[1];
      if (!(sc.box_x > 0.0 && sc.box_y > 0.0 && sc.box_x <= 1e3 && sc.box_y <= 1e3))
        throw InputError(source, "container.size", show(r.node("size")),
                         "expected two lengths [x, y] in (0, 1e3] m");
      sc.container_material = material("container.material", r.string("material", names.front()));
      r.finish("size, material");
    } else if (!sc.explicit_particles()) {
      throw InputError(source, "container", "",
                       "missing; expected [container] with size = [x, y] (m)");
    }
  });
  if (problems.size() > before_container)
    stop_if_any();  // the bed and the projectile are checked against the container

  section([&] {
    if (!sc.explicit_particles()) {
      const toml::table* bt = top.subtable("bed");
      if (!bt) throw InputError(source, "bed", "", "missing; expected a [bed] table");
      Reader r(*bt, "bed", source);
      BedSpec& b = sc.bed;
      b.material = r.string("material", names.front());
      sc.bed_material = material("bed.material", b.material);
      b.file = r.string("file", "");
      b.diameter_min = r.bounded("diameter_min", 0.0, 1e-6, 1e3, "m");
      b.diameter_max = r.bounded("diameter_max", 0.0, 1e-6, 1e3, "m");
      if (b.file.empty()) {
        if (!r.has("diameter_min"))
          throw InputError(source, "bed.diameter_min", "",
                           "missing; expected the smallest grain diameter (m)");
        if (!r.has("diameter_max"))
          throw InputError(source, "bed.diameter_max", "",
                           "missing; expected the largest grain diameter (m)");
        if (b.diameter_max < b.diameter_min)
          fail(source, "bed.diameter_max", b.diameter_max, "expected >= bed.diameter_min");
        const bool has_grains = r.has("grains"), has_height = r.has("height");
        if (has_grains == has_height)
          throw InputError(source, "bed", "",
                           "expected exactly one of grains (a count) or height (m)");
        if (has_grains) b.grains = r.integer("grains", 0, 1, kMostGrains);
        if (has_height) b.height = r.bounded("height", 0.0, 1e-6, 1e3, "m");
        if (b.diameter_max >= std::min(sc.box_x, sc.box_y))
          fail(source, "bed.diameter_max", b.diameter_max,
               "expected grains smaller than the container");
        if (has_height) {  // the count a bed of that height holds, bounded like `grains`
          const double d = 0.5 * (b.diameter_min + b.diameter_max);
          const double count =
              0.58 * sc.box_x * sc.box_y * b.height / (std::numbers::pi / 6 * d * d * d);
          if (!(count <= double(kMostGrains)))
            fail(source, "bed.height", b.height,
                 "expected a bed of at most 1e8 grains (this height holds about " +
                     (std::ostringstream() << count).str() + ")");
        }
      }
      b.settle_time_max = r.bounded("settle_time_max", b.settle_time_max, 1e-9, kLongestRun, "s");
      b.rest_energy = r.bounded("rest_energy", b.rest_energy, 1e-12, 1e3, "of m g d per grain");
      b.softening =
          r.bounded("softening", b.softening, 1.0, 1e6, "(E is divided by it during deposition)");
      b.restitution = r.number("restitution", b.restitution);
      if (r.has("restitution") && !(b.restitution > 0.0 && b.restitution <= 1.0))
        fail(source, "bed.restitution", b.restitution,
             "expected a restitution coefficient in (0, 1] for the deposition");
      b.steps_per_contact = r.bounded("steps_per_contact", b.steps_per_contact, 10.0, 1e5,
                                      "time steps per contact (at least 10: the stability limit)");
      // Drag rates: above 1e4 1/s the drag would act faster than the grains' own collisions.
      b.relax_damping = r.bounded("relax_damping", b.relax_damping, 0.0, 1e4, "1/s");
      b.stiffening_damping =
          r.bounded("stiffening_damping", 10.0 * b.relax_damping, 0.0, 1e5, "1/s");
      b.sleep = r.boolean("sleep", b.sleep);
      r.finish(
          "material, file, diameter_min, diameter_max, grains, height, settle_time_max, "
          "rest_energy, "
          "softening, restitution, steps_per_contact, relax_damping, stiffening_damping, sleep");
    }
  });
  section([&] {  // the projectile is read even when the bed is not, so that both are said
    if (!sc.explicit_particles()) {
      const toml::table* pt = top.subtable("projectile");
      if (!pt) throw InputError(source, "projectile", "", "missing; expected a [projectile] table");
      Reader p(*pt, "projectile", source);
      if (!p.has("diameter"))
        throw InputError(source, "projectile.diameter", "", "missing; expected a diameter (m)");
      sc.projectile.diameter = p.bounded("diameter", 0.0, 1e-6, 1e3, "m");
      if (sc.projectile.diameter >= std::min(sc.box_x, sc.box_y))
        fail(source, "projectile.diameter", sc.projectile.diameter,
             "expected a projectile narrower than the container (" +
                 std::to_string(std::min(sc.box_x, sc.box_y)) + " m)");
      sc.projectile.material = p.string("material", names.front());
      sc.projectile_material = material("projectile.material", sc.projectile.material);
      sc.projectile.speeds = p.numbers("speeds", 0);
      if (sc.projectile.speeds.empty())
        throw InputError(source, "projectile.speeds", "[]",
                         "expected one or more impact speeds (m/s)");
      for (double v : sc.projectile.speeds)
        if (!(v > 0.0 && v <= kFastestImpact))
          fail(source, "projectile.speeds", v, "expected impact speeds in (0, 1e3] m/s");
      p.finish("diameter, material, speeds");
    } else {
      if (root.contains("bed") || root.contains("projectile"))
        throw InputError(
            source, "particles", "",
            "a scene lists explicit [[particles]] or a [bed] with a [projectile], not both");
    }
  });
  section([&] { top.finish(kTop); });
  stop_if_any();
  if (sc.explicit_particles()) {
    std::vector<dem::ParticleSpec> specs;
    for (const auto& p : sc.particles) specs.push_back(p.spec);
    check_particles(sc, specs, source, "particle");
  }

  // The time step: "auto", or a value below the stability limit (10 steps per contact at the
  // fastest expected speed).
  {
    std::vector<dem::ParticleSpec> extremes;
    double speed = 1.0;
    if (sc.explicit_particles()) {
      for (const auto& p : sc.particles) {
        extremes.push_back(p.spec);
        speed = std::max(speed, 2.0 * norm(p.spec.velocity));
      }
    } else {
      if (sc.bed.file.empty()) {
        extremes.push_back({{}, {}, {}, 0.5 * sc.bed.diameter_min, sc.bed_material});
        extremes.push_back({{}, {}, {}, 0.5 * sc.bed.diameter_max, sc.bed_material});
      }
      extremes.push_back({{}, {}, {}, 0.5 * sc.projectile.diameter, sc.projectile_material});
      speed = *std::max_element(sc.projectile.speeds.begin(), sc.projectile.speeds.end());
    }
    if (sc.run.dt > 0.0 && !extremes.empty()) {
      const double limit =
          dem::Engine::shortest_contact_time(sc.material_table(), sc.walls(), extremes, speed) /
          10.0;
      if (sc.run.dt > limit) {
        std::ostringstream expect;
        expect << "expected a time step below the stability limit " << limit
               << " s (10 steps per contact at " << speed << " m/s), or \"auto\"";
        fail(source, "run.dt", sc.run.dt, expect.str());
      }
    }
  }
  return sc;
}

std::string preset_path(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(GI_SCENE_DIR) / (name + ".toml");
  return std::filesystem::exists(p) ? p.string() : std::string();
}

std::vector<std::string> preset_names() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(GI_SCENE_DIR, ec))
    if (e.path().extension() == ".toml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

Scene load_scene(const std::string& path_or_preset, const std::vector<std::string>& overrides,
                 const std::string& profile) {
  std::string path = path_or_preset;
  if (!std::filesystem::is_regular_file(path)) {  // a directory of that name is not a scene
    path = preset_path(path_or_preset);
    if (path.empty()) {
      std::string list;
      for (const auto& n : preset_names()) list += (list.empty() ? "" : ", ") + n;
      throw InputError(path_or_preset + ": no such scene file or preset (presets: " + list + ")");
    }
  }
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scene file");
  std::stringstream text;
  text << in.rdbuf();
  if (profile.empty()) return parse_scene(text.str(), path, overrides);
  const RunProfile* chosen = find_run_profile(profile);
  if (!chosen) {
    std::string names;
    for (const auto& p : run_profiles()) names += (names.empty() ? "" : ", ") + std::string(p.name);
    throw InputError("--profile", "", profile, "expected one of: " + names);
  }
  std::vector<std::string> all = chosen->overrides;
  all.insert(all.end(), overrides.begin(), overrides.end());
  Scene scene = parse_scene(text.str(), path, all);
  scene.profile = profile;
  return scene;
}

}  // namespace gi::dem_run
