#include "src/dem_run/impact.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <type_traits>

#include "dem/binary_archive.hpp"
#include "dem/impact_setup.hpp"
#include "src/io/checked_file.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run {

std::vector<double> time_average(const std::vector<double>& t, const std::vector<double>& f,
                                 double window) {
  std::vector<double> out(f.size(), 0.0);
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    while (hi < f.size() && t[hi] <= t[k] + 0.5 * window) sum += f[hi++];
    while (t[lo] < t[k] - 0.5 * window) sum -= f[lo++];
    out[k] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

bool below_threshold(double speed, double contacts, double threshold) {
  return speed < threshold && contacts > 0;
}

bool rest_reached(double t, double speed, double contacts, double threshold, double hold,
                  double& below_since) {
  if (!below_threshold(speed, contacts, threshold)) {
    below_since = -1.0;
    return false;
  }
  if (below_since < 0.0) below_since = t;
  return t - below_since >= hold;
}

bool halt_expired(double t, double t_halt, double after_halt) {
  return after_halt > 0.0 && t_halt >= 0.0 && t - t_halt >= after_halt;
}

std::string end_reached(double t, double speed, double contacts, double threshold,
                        const RunSpec& run, double& below_since, double& t_halt) {
  if (t_halt < 0.0 && below_threshold(speed, contacts, threshold)) t_halt = t;
  if (rest_reached(t, speed, contacts, threshold, run.hold, below_since)) return "rest";
  if (halt_expired(t, t_halt, run.after_halt)) return "halted";
  return {};
}

void set_depth_at_stop(ImpactResult& r) {
  r.depth = r.z.empty() ? 0.0 : r.z.back();
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (r.t[k] >= r.t_stop) {
      r.depth = r.z[k];
      break;
    }
}

void set_halt(ImpactResult& r, double threshold) {
  r.t_halt = -1.0, r.depth_halt = 0.0;
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (below_threshold(std::abs(r.v[k]), r.contacts[k], threshold)) {
      r.t_halt = r.t[k], r.depth_halt = r.z[k];
      return;
    }
}

namespace {

Snapshot take_snapshot(const dem::Engine& e, double time, double axis_y, double slab) {
  Snapshot s;
  s.time = time;
  s.particles = e.particle_specs();
  for (std::uint32_t id = 0; id < e.size(); ++id) {
    s.forces.push_back(e.contact_force(id));
    s.asleep.push_back(e.asleep(id) ? 1 : 0);
  }
  e.for_each_contact([&](const dem::ContactView& c) {
    // The slab |y − y_axis| < slab/2 through the impact axis (the paper's Fig. 5 cross-section).
    if (std::abs(c.xa.y - axis_y) < 0.5 * slab || std::abs(c.xb.y - axis_y) < 0.5 * slab)
      s.contacts.push_back(c);
  });
  return s;
}

constexpr std::uint64_t kImpactMagic = 0x4749494d50434b32ull;  // "GIIMPCK2"
// The payload's layout; raise it whenever Loop, the trace or Engine::save changes.
constexpr std::uint32_t kCheckpointVersion = 3;

// Everything an impact needs to continue: the loop's own state, the trace so far and the engine.
struct Loop {
  std::uint32_t proj = 0;
  double z0 = 0.0, t_start = 0.0, below_since = -1.0;
  std::uint64_t next_snapshot = 0;
  double wall_before = 0.0;  // wall seconds of the earlier segments of a resumed run
};

void save_checkpoint(const std::string& path, const Loop& loop, const ImpactResult& r,
                     const dem::Engine& e) {
  std::ostringstream o(std::ios::binary);
  dem::BinaryWriter w(o);
  w.pod(loop);
  w.pod(r.v0), w.pod(r.mass), w.pod(r.diameter), w.pod(r.dt), w.pod(r.particles);
  w.vec(r.t), w.vec(r.z), w.vec(r.v), w.vec(r.F), w.vec(r.contacts);
  w.pod(static_cast<std::uint64_t>(r.snapshots.size()));
  for (const Snapshot& s : r.snapshots)
    w.pod(s.time), w.vec(s.particles), w.vec(s.forces), w.vec(s.asleep), w.vec(s.contacts);
  e.save(o);
  if (!o) throw std::runtime_error("cannot serialise the checkpoint");
  io::write_checked_file(path, kImpactMagic, kCheckpointVersion, o.str());
}

dem::Engine load_checkpoint(const std::string& path, double v0, Loop& loop, ImpactResult& r) {
  // The checksum has been verified: what follows reads a file this tool wrote whole.
  std::istringstream in(io::read_checked_file(path, kImpactMagic, kCheckpointVersion),
                        std::ios::binary);
  try {
    dem::BinaryReader rd(in);
    loop = rd.pod<Loop>();
    r.v0 = rd.pod<double>(), r.mass = rd.pod<double>(), r.diameter = rd.pod<double>(),
    r.dt = rd.pod<double>();
    r.particles = rd.pod<std::size_t>();
    if (r.v0 != v0) throw std::runtime_error("it is for v0 = " + std::to_string(r.v0) + " m/s");
    rd.vec(r.t), rd.vec(r.z), rd.vec(r.v), rd.vec(r.F), rd.vec(r.contacts);
    r.snapshots.resize(static_cast<std::size_t>(rd.pod<std::uint64_t>()));
    for (Snapshot& s : r.snapshots)
      s.time = rd.pod<double>(), rd.vec(s.particles), rd.vec(s.forces), rd.vec(s.asleep),
      rd.vec(s.contacts);
    dem::Engine e = dem::Engine::load(in);
    if (loop.proj >= e.size())
      throw std::runtime_error("its projectile index " + std::to_string(loop.proj) +
                               " is not one of its " + std::to_string(e.size()) + " particles");
    if (in.peek() != std::char_traits<char>::eof())
      throw std::runtime_error("bytes left over after the engine's state");
    return e;
  } catch (const io::InputError&) {
    throw;
  } catch (const std::exception& ex) {
    throw io::InputError(path, "", "", std::string("not a usable checkpoint: ") + ex.what());
  }
}

// The steps taken: with the adaptive step, dt is their mean over the run.
void fill_steps(ImpactResult& r, const dem::Engine& e, double t) {
  r.dt_mode = e.settings().adaptive_dt ? "adaptive" : "fixed";
  r.dt_min = e.smallest_step(), r.dt_max = e.largest_step();
  if (e.settings().adaptive_dt && e.steps() > 0) r.dt = t / static_cast<double>(e.steps());
}

// The engine of one impact: the bed's grains, the projectile at the bed's centre just touching
// the grains under it and moving down at v0 (its id in `projectile`), the bed's springs restored
// (grain ids are the bed's indices).
dem::Engine impact_engine(const Scene& scene, const std::vector<dem::ParticleSpec>& grains,
                          const std::vector<dem::SpringRecord>& springs, double v0, int threads,
                          std::uint32_t& projectile) {
  std::vector<dem::ParticleSpec> ps = grains;
  projectile =
      dem::add_projectile(ps, 0.5 * scene.box_x, 0.5 * scene.box_y, 0.5 * scene.projectile.diameter,
                          scene.projectile_material, v0, 0.0);
  dem::Engine e(scene.impact_material_table(v0), scene.walls(), ps,
                scene.engine_settings(v0, threads));
  if (!springs.empty()) {
    try {
      e.set_springs(springs);
    } catch (const std::invalid_argument& x) {
      throw io::InputError(std::string("the bed's contact springs do not belong to its grains (") +
                           x.what() + "); prepare the bed again");
    }
  }
  return e;
}

}  // namespace

ImpactResult run_impact(const Scene& scene, const std::vector<dem::ParticleSpec>& grains,
                        const std::vector<dem::SpringRecord>& springs, double v0, int threads,
                        const std::function<void(const ImpactProgress&)>& progress,
                        const CheckpointOptions& checkpoint) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cy = 0.5 * scene.box_y;  // the snapshots' slab is centred on the impact axis
  ImpactResult r;
  Loop loop;
  std::optional<dem::Engine> engine;
  // A run that has a checkpoint (it resumed from one or wrote one) and reaches t_max short of
  // rest keeps a final one, so that --resume with a larger run.t_max extends it; short runs
  // that never checkpointed leave nothing behind.
  bool checkpointed = false;
  if (checkpoint.resume && !checkpoint.path.empty() && std::filesystem::exists(checkpoint.path)) {
    checkpointed = true;
    engine.emplace(load_checkpoint(checkpoint.path, v0, loop, r));
    engine->set_threads(threads);
  } else {
    engine.emplace(impact_engine(scene, grains, springs, v0, threads, loop.proj));
    loop.z0 = engine->position(loop.proj).z;
    r.v0 = v0;
    r.mass = engine->mass(loop.proj);
    r.diameter = scene.projectile.diameter;
    r.dt = engine->dt();
    r.particles = engine->size();
    loop.t_start = engine->time();
  }
  r.contact_height = loop.z0 - 0.5 * r.diameter;
  dem::Engine& e = *engine;
  const std::uint32_t proj = loop.proj;
  const double slab =
      scene.output.slab_width > 0.0 ? scene.output.slab_width : scene.projectile.diameter * 2.0;
  const long per_sample = std::max(1L, std::lround(scene.output.trace_interval / e.dt()));
  const bool adaptive = e.settings().adaptive_dt;
  auto elapsed = [&] {
    return loop.wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  auto sample = [&](double t) {
    r.t.push_back(t);
    r.z.push_back(loop.z0 - e.position(proj).z);
    r.v.push_back(-e.velocity(proj).z);
    r.F.push_back(e.contact_force(proj).z);
    r.contacts.push_back(e.contact_count(proj));
  };
  auto save = [&] {  // the state after the latest sample, with the wall time so far
    Loop saved = loop;
    saved.wall_before = elapsed();
    save_checkpoint(checkpoint.path, saved, r, e);
  };
  if (r.t.empty()) sample(0.0);
  const double threshold = scene.run.stop_ratio * v0;
  set_halt(r, threshold);  // a resumed run may have halted before its checkpoint
  auto last_report = std::chrono::steady_clock::now();
  auto last_checkpoint = last_report;
  long steps_at_report = e.steps();
  // The rate shown is a moving average over reports (weight 0.3 for the newest), so that one
  // interval that spans a pause (a job suspended with SIGSTOP, Ctrl-Z, a slow checkpoint) does
  // not show a rate and an ETA a thousand times off for the next minute of a log.
  double rate = 0.0;
  r.ended = "t_max";
  while (true) {
    double t = 0.0;
    if (adaptive) {  // samples on the trace grid exactly; the engine cuts each interval
      t = static_cast<double>(r.t.size()) * scene.output.trace_interval;
      e.advance_to(loop.t_start + t);
    } else {
      e.run(per_sample);
      t = e.time() - loop.t_start;
    }
    sample(t);
    while (loop.next_snapshot < scene.output.snapshots.size() &&
           scene.output.snapshots[loop.next_snapshot] <= t + 0.5 * e.dt())
      r.snapshots.push_back(take_snapshot(e, t, cy, slab)), ++loop.next_snapshot;
    const std::string end = end_reached(t, std::abs(r.v.back()), r.contacts.back(), threshold,
                                        scene.run, loop.below_since, r.t_halt);
    if (end == "rest") {
      r.ended = end;
      r.t_stop = loop.below_since;
      break;
    }
    const bool halted = end == "halted";
    if (halted || t >= scene.run.t_max) {
      if (halted) r.ended = end;
      if (checkpointed) {
        save();
        r.checkpoint_kept = true;
      }
      r.t_stop = halted ? r.t_halt : t;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!checkpoint.path.empty()) {
      const bool stop_here = (checkpoint.stop_at > 0.0 && t >= checkpoint.stop_at) ||
                             (checkpoint.stop_requested != nullptr && *checkpoint.stop_requested);
      const bool due =
          checkpoint.every_seconds > 0.0 &&
          std::chrono::duration<double>(now - last_checkpoint).count() >= checkpoint.every_seconds;
      if (stop_here || due) {
        save();
        last_checkpoint = now;
        checkpointed = true;
        if (stop_here) {
          r.ended = "interrupted";
          r.t_stop = t;
          r.depth = r.z.back();
          r.steps = e.steps();
          r.wall_seconds = elapsed();
          fill_steps(r, e, t);
          return r;
        }
      }
    }
    if (progress) {
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (since > 0.5) {
        ImpactProgress p;
        p.time = t, p.t_max = scene.run.t_max, p.depth = r.z.back(), p.speed = r.v.back();
        const double recent = static_cast<double>(e.steps() - steps_at_report) / since;
        rate = rate > 0.0 ? 0.3 * recent + 0.7 * rate : recent;
        p.steps_per_second = rate;
        // To t_max, or to the halt's end once halted: an upper bound (rest may come sooner).
        const double end = r.t_halt >= 0.0 && scene.run.after_halt > 0.0
                               ? std::min(scene.run.t_max, r.t_halt + scene.run.after_halt)
                               : scene.run.t_max;
        p.eta_seconds = std::max(0.0, end - t) / e.dt() / std::max(1.0, p.steps_per_second);
        if (adaptive) p.dt = e.dt();
        if (scene.sleep.enabled) p.awake = e.awake_count(), p.particles = e.size();
        progress(p);
        last_report = now;
        steps_at_report = e.steps();
      }
    }
  }
  set_depth_at_stop(r);  // the sample where the speed first stayed below the threshold
  set_halt(r, threshold);
  r.F_avg = time_average(r.t, r.F, scene.output.force_window);
  r.steps = e.steps();
  r.awake_at_end = e.awake_count();
  r.wall_seconds = elapsed();
  fill_steps(r, e, r.t.back());
  if (!checkpoint.path.empty() && !r.checkpoint_kept) {
    std::error_code ignored;
    std::filesystem::remove(checkpoint.path, ignored);  // complete: the checkpoint has served
  }
  return r;
}

ImpactPlan plan_impact(const Scene& scene, const std::vector<dem::ParticleSpec>& grains,
                       const std::vector<dem::SpringRecord>& springs, double v0, int threads,
                       long probe_steps) {
  ImpactPlan plan;
  plan.dt_mode = scene.run.adaptive_dt ? "adaptive" : "fixed";
  if (grains.empty() || probe_steps <= 0) {
    // No bed yet: its smallest and largest grains and the projectile stand for it.
    std::vector<dem::ParticleSpec> ps = grains;
    if (ps.empty())
      for (double d : {scene.bed.diameter_min, scene.bed.diameter_max})
        ps.push_back({{}, {}, {}, 0.5 * d, scene.bed_material});
    ps.push_back({{}, {}, {}, 0.5 * scene.projectile.diameter, scene.projectile_material});
    plan.dt = scene.run.dt > 0.0
                  ? scene.run.dt
                  : dem::Engine::automatic_time_step(scene.impact_material_table(v0), scene.walls(),
                                                     ps, v0, scene.run.steps_per_contact);
  } else {
    std::uint32_t projectile = 0;
    dem::Engine e = impact_engine(scene, grains, springs, v0, threads, projectile);
    plan.dt = e.dt();
    e.run(std::max(1L, probe_steps / 10));  // warm-up: first touches of every array
    const auto t0 = std::chrono::steady_clock::now();
    e.run(probe_steps);
    plan.seconds_per_step =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
        static_cast<double>(probe_steps);
  }
  plan.steps_to_t_max = std::lround(std::ceil(scene.run.t_max / plan.dt));
  return plan;
}

}  // namespace gi::dem_run
