// Time scales of Hertz contacts and the automatic time step.
//
// Two bounds, and the automatic step (Engine::automatic_time_step) takes the smaller:
//  * the contact: the Hertz contact duration at relative speed v,
//      t_c = 2 B(2/5, 1/2)/(5/2) (15/16)^{2/5} (m*² / (R* E*² v))^{1/5} ≈ 2.868 (…)^{1/5},
//    shrinks slowly with v; the step resolves the shortest contact at the fastest expected speed
//    with `steps_per_contact` steps (default 50: the contact-theory tests show overlap,
//    duration and peak force within 0.05% and restitution within 0.7% at that resolution);
//  * the conventional 0.2 T_R, with the Rayleigh time T_R = π R √(ρ/G) / (0.1631 ν + 0.8766) of
//    the smallest sphere (the time a Rayleigh wave takes to cross it).
//
// The adaptive step (EngineSettings::adaptive_dt) applies the same two bounds to the state
// rather than to a speed fixed in advance. Before each step it takes
//    v = max(|v|max, v_ξ),  v_ξ = √(16 E* √R* ξ_max^{5/2} / (15 m*)),
// the fastest particle's speed (the relative contact speed of a grain hit at rest, the
// convention of the fixed step) and the speed of the collision whose peak overlap is the largest
// overlap now in the packing (a contact loaded slowly to ξ is as stiff as that collision at its
// peak, so a heavy, slow projectile is resolved as well as a fast one), with the constants of the
// shortest contact between any two sphere sizes or a sphere and a wall (the smallest spheres:
// conservative for every other contact). The step is then t_c(v) / steps_per_contact, at most
// 0.2 T_R, and grows by at most 2% per step (it shrinks at once). Only particles with a
// neighbour pair or a wall candidate count (a splashed grain in free flight touches nothing).
// Measured (docs/benchmarks.md): the s1 impact to rest takes 1.16× fewer steps than at the fixed
// automatic step; the grains that the projectile and the landing splash set moving keep the
// fastest near speed close to the projectile's own for most of the impact.
#pragma once

namespace gi::dem {

// Rayleigh time of a sphere of radius R, density ρ, shear modulus G and Poisson ratio ν.
double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio);

// The exact constant of t_c above (≈ 2.868) and of ξ_max = (15 m* v² / (16 E* √R*))^{2/5}.
double hertz_duration_constant();
double hertz_contact_time(double effective_mass, double effective_radius, double effective_modulus,
                          double speed);
double hertz_max_overlap(double effective_mass, double effective_radius, double effective_modulus,
                         double speed);
// The speed of the collision whose peak overlap is ξ: the inverse of hertz_max_overlap, written
// v² = c ξ^{5/2}; this returns c = 16 E* √R* / (15 m*).
double overlap_speed_coefficient(double effective_mass, double effective_radius,
                                 double effective_modulus);
// Peak force k_n ξ_max^{3/2} of the same collision.
double hertz_peak_force(double effective_mass, double effective_radius, double effective_modulus,
                        double speed);

}  // namespace gi::dem
