#include "src/dem_run/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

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

  double number(const std::string& k) {
    const toml::node& n = node(k);
    if (auto v = n.value<double>(); v && (n.is_floating_point() || n.is_integer())) return *v;
    throw InputError(source_, key(k), show(n), "expected a number");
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
  long integer(const std::string& k, long fallback, long min) {
    if (!has(k)) return fallback;
    const toml::node& n = node(k);
    if (!n.is_integer()) throw InputError(source_, key(k), show(n), "expected an integer");
    const long v = static_cast<long>(*n.value<std::int64_t>());
    if (v < min)
      throw InputError(source_, key(k), show(n), "expected an integer >= " + std::to_string(min));
    return v;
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

  if (const toml::table* t = top.subtable("scene")) {
    Reader r(*t, "scene", source);
    sc.name = r.string("name", "");
    sc.seed = static_cast<unsigned long>(r.integer("seed", 1, 0));
    r.finish("name, seed");
  }

  // Materials: [materials.<name>] tables.
  std::vector<std::string> names;
  const toml::table* mats = top.subtable("materials");
  if (!mats || mats->empty())
    throw InputError(source, "materials", "",
                     "missing; expected at least one [materials.<name>] table");
  for (auto&& [k, v] : *mats) {
    const std::string name(k.str());
    const std::string key = "materials." + name;
    if (!v.is_table()) throw InputError(source, key, show(v), "expected a table [" + key + "]");
    Reader r(*v.as_table(), key, source);
    dem::Material m;
    m.name = name;
    m.density = r.positive("density", "kg/m^3");
    m.youngs_modulus = r.positive("youngs_modulus", "Pa");
    m.poisson_ratio = r.number("poisson_ratio");
    if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
      fail(source, key + ".poisson_ratio", m.poisson_ratio, "expected a value in (-1, 0.5)");
    m.friction = r.number("friction");
    if (!(m.friction >= 0.0) || !std::isfinite(m.friction))
      fail(source, key + ".friction", m.friction, "expected a friction coefficient >= 0");
    m.restitution = r.number("restitution");
    if (!(m.restitution > 0.0 && m.restitution <= 1.0))
      fail(source, key + ".restitution", m.restitution,
           "expected a restitution coefficient in (0, 1]");
    r.finish("density, youngs_modulus, poisson_ratio, friction, restitution");
    sc.materials.push_back(m);
    names.push_back(name);
  }
  std::string all_names;
  for (const auto& n : names) all_names += (all_names.empty() ? "" : ", ") + n;
  auto material = [&](const std::string& key, const std::string& value) {
    const auto it = std::find(names.begin(), names.end(), value);
    if (it == names.end())
      throw InputError(source, key, "\"" + value + "\"",
                       "expected a material defined under [materials]: " + all_names);
    return static_cast<int>(it - names.begin());
  };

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
        if (!(sc.run.dt > 0.0))
          fail(source, "run.dt", sc.run.dt,
               "expected \"auto\", \"adaptive\" or a positive time step (s)");
      }
    }
    sc.run.steps_per_contact = r.positive("steps_per_contact", "steps", sc.run.steps_per_contact);
    if (sc.run.steps_per_contact < 10.0)
      fail(source, "run.steps_per_contact", sc.run.steps_per_contact,
           "expected at least 10 steps per contact");
    sc.run.t_max = r.positive("t_max", "s", sc.run.t_max);
    sc.run.stop_ratio = r.positive("stop_ratio", "of v0", sc.run.stop_ratio);
    if (sc.run.stop_ratio >= 1.0)
      fail(source, "run.stop_ratio", sc.run.stop_ratio, "expected a fraction of v0 in (0, 1)");
    sc.run.hold = r.number("hold", sc.run.hold);
    if (!(sc.run.hold >= 0.0)) fail(source, "run.hold", sc.run.hold, "expected a time >= 0 (s)");
    sc.run.after_halt = r.number("after_halt", sc.run.after_halt);
    if (!(sc.run.after_halt == 0.0 || sc.run.after_halt >= sc.run.hold)) {
      std::ostringstream hold;
      hold << sc.run.hold;
      fail(source, "run.after_halt", sc.run.after_halt,
           "expected 0 (off) or a time of at least run.hold (" + hold.str() +
               " s), so that a halted ball can still come to rest");
    }
    sc.run.threads = static_cast<int>(r.integer("threads", 0, 0));
    sc.run.min_particles_per_thread =
        static_cast<int>(r.integer("min_particles_per_thread", 2000, 1));
    const std::string cap = r.string("coulomb_truncation", "spring");
    if (cap != "spring" && cap != "spring+damping")
      throw InputError(source, "run.coulomb_truncation", cap,
                       "expected \"spring\" (the spring alone holds mu F_n when sliding) or "
                       "\"spring+damping\" (LAMMPS's rule, for comparisons)");
    sc.run.damping_in_spring = cap == "spring+damping";
    sc.run.max_overlap = r.number("max_overlap", sc.run.max_overlap);
    if (!(sc.run.max_overlap > 0.0 && sc.run.max_overlap <= 0.5))
      fail(source, "run.max_overlap", sc.run.max_overlap,
           "expected a fraction of the smaller radius in (0, 0.5] (Hertz's law assumes small "
           "overlaps)");
    sc.run.restore_springs = r.boolean("restore_springs", sc.run.restore_springs);
    r.finish(
        "dt, steps_per_contact, t_max, stop_ratio, hold, after_halt, threads, "
        "min_particles_per_thread, "
        "coulomb_truncation, max_overlap, restore_springs");
  }
  {
    // Off by default for impacts: on s1 it moved t_stop by 41% (docs/benchmarks.md); bed
    // deposition sleeps unless bed.sleep = false.
    sc.sleep.enabled = false;
    if (const toml::table* t = top.subtable("sleep")) {
      Reader r(*t, "sleep", source);
      sc.sleep.enabled = r.boolean("enabled", false);
      sc.sleep.speed = r.positive("speed", "m/s", sc.sleep.speed);
      sc.sleep.force_ratio = r.positive("force_ratio", "of the weight", sc.sleep.force_ratio);
      sc.sleep.quiet_steps = static_cast<int>(r.integer("quiet_steps", sc.sleep.quiet_steps, 1));
      sc.sleep.wake_on_force = r.boolean("wake_on_force", sc.sleep.wake_on_force);
      r.finish("enabled, speed, force_ratio, quiet_steps, wake_on_force");
    }
  }
  if (const toml::table* t = top.subtable("output")) {
    Reader r(*t, "output", source);
    sc.output.directory = r.string("directory", sc.output.directory);
    sc.output.trace_interval = r.positive("trace_interval", "s", sc.output.trace_interval);
    sc.output.force_window = r.positive("force_window", "s", sc.output.force_window);
    if (r.has("snapshots")) {
      sc.output.snapshots = r.numbers("snapshots", 0);
      for (double s : sc.output.snapshots)
        if (!(s >= 0.0))
          fail(source, "output.snapshots", s, "expected times >= 0 (s after first contact)");
      std::sort(sc.output.snapshots.begin(), sc.output.snapshots.end());
    }
    sc.output.slab_width = r.number("slab_width", 0.0);
    if (!(sc.output.slab_width >= 0.0))
      fail(source, "output.slab_width", sc.output.slab_width, "expected a width >= 0 (m)");
    r.finish("directory, trace_interval, force_window, snapshots, slab_width");
  }

  // Explicit particles ([[particles]]) or a bed with a projectile.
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
  if (const toml::table* t = top.subtable("container")) {
    Reader r(*t, "container", source);
    const auto size = r.numbers("size", 2);
    sc.box_x = size[0], sc.box_y = size[1];
    if (!(sc.box_x > 0.0 && sc.box_y > 0.0))
      throw InputError(source, "container.size", show(r.node("size")),
                       "expected two positive lengths [x, y] (m)");
    sc.container_material = material("container.material", r.string("material", names.front()));
    r.finish("size, material");
  } else if (!sc.explicit_particles()) {
    throw InputError(source, "container", "",
                     "missing; expected [container] with size = [x, y] (m)");
  }

  if (!sc.explicit_particles()) {
    const toml::table* bt = top.subtable("bed");
    if (!bt) throw InputError(source, "bed", "", "missing; expected a [bed] table");
    Reader r(*bt, "bed", source);
    BedSpec& b = sc.bed;
    b.material = r.string("material", names.front());
    sc.bed_material = material("bed.material", b.material);
    b.file = r.string("file", "");
    b.diameter_min = r.has("diameter_min") ? r.positive("diameter_min", "m") : 0.0;
    b.diameter_max = r.has("diameter_max") ? r.positive("diameter_max", "m") : 0.0;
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
      if (has_grains) b.grains = r.integer("grains", 0, 1);
      if (has_height) b.height = r.positive("height", "m");
      if (b.diameter_max >= std::min(sc.box_x, sc.box_y))
        fail(source, "bed.diameter_max", b.diameter_max,
             "expected grains smaller than the container");
    }
    b.settle_time_max = r.positive("settle_time_max", "s", b.settle_time_max);
    b.rest_energy = r.positive("rest_energy", "of m g d per grain", b.rest_energy);
    b.softening = r.number("softening", b.softening);
    if (!(b.softening >= 1.0))
      fail(source, "bed.softening", b.softening,
           "expected a factor >= 1 (E is divided by it during deposition)");
    b.restitution = r.number("restitution", b.restitution);
    if (r.has("restitution") && !(b.restitution > 0.0 && b.restitution <= 1.0))
      fail(source, "bed.restitution", b.restitution,
           "expected a restitution coefficient in (0, 1] for the deposition");
    b.steps_per_contact = r.number("steps_per_contact", b.steps_per_contact);
    if (!(b.steps_per_contact >= 10.0))
      fail(source, "bed.steps_per_contact", b.steps_per_contact,
           "expected at least 10 time steps per contact (the stability limit)");
    b.relax_damping = r.number("relax_damping", b.relax_damping);
    if (!(b.relax_damping >= 0.0))
      fail(source, "bed.relax_damping", b.relax_damping,
           "expected a drag rate >= 0 (1/s) for the relaxation after the fall");
    b.stiffening_damping = r.number("stiffening_damping", 10.0 * b.relax_damping);
    if (!(b.stiffening_damping >= 0.0))
      fail(source, "bed.stiffening_damping", b.stiffening_damping,
           "expected a drag rate >= 0 (1/s) for the re-stiffening stages");
    b.sleep = r.boolean("sleep", b.sleep);
    r.finish(
        "material, file, diameter_min, diameter_max, grains, height, settle_time_max, rest_energy, "
        "softening, restitution, steps_per_contact, relax_damping, stiffening_damping, sleep");

    const toml::table* pt = top.subtable("projectile");
    if (!pt) throw InputError(source, "projectile", "", "missing; expected a [projectile] table");
    Reader p(*pt, "projectile", source);
    sc.projectile.diameter = p.positive("diameter", "m");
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
      if (!(v > 0.0) || !std::isfinite(v))
        fail(source, "projectile.speeds", v, "expected positive impact speeds (m/s)");
    p.finish("diameter, material, speeds");
  } else {
    if (root.contains("bed") || root.contains("projectile"))
      throw InputError(
          source, "particles", "",
          "a scene lists explicit [[particles]] or a [bed] with a [projectile], not both");
  }
  top.finish(kTop);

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

Scene load_scene(const std::string& path_or_preset, const std::vector<std::string>& overrides) {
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
  return parse_scene(text.str(), path, overrides);
}

}  // namespace gi::dem_run
