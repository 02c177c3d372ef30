#pragma once
// Closed-form solutions of special cases of the Poncelet law, the references against which
// both solvers are tested (and usable on their own). Symbols: m (kg), g (m/s^2), v0 (m/s).

namespace gi::models {

// Principal branch W0 of the Lambert W function, x >= -1/e (Halley iteration).
double lambert_w0(double x);

// Katsuragi–Durian: constant h (kg/m) with linear f = k z (N/m), k > 0, h > 0:
// d = y/a + W0(x)/a with a = 2h/m, c = 2k/m, beta = (2g + c/a)/a, y = a^2 beta / c,
// x = (a^2/c)(v0^2 - beta) e^{-y}.
double katsuragi_durian_depth(double m, double g, double h, double k, double v0);

// Constant net resistance: v dv/dz = -C - B v^2 with B = h/m, C = F0/m - g > 0 (F0 the
// constant resistance, N): d = ln(1 + B v0^2 / C) / (2B), t = atan(v0 sqrt(B/C)) / sqrt(BC).
double constant_resistance_depth(double m, double g, double h, double f0, double v0);
double constant_resistance_time(double m, double g, double h, double f0, double v0);

// h = 0 with f = k z: a harmonic half-swing about m g / k.
// d = g/w^2 + sqrt(g^2/w^4 + v0^2/w^2), t = (pi - atan(v0 w / g)) / w, w = sqrt(k/m).
double oscillator_depth(double m, double g, double k, double v0);
double oscillator_time(double m, double g, double k, double v0);

// f = 0 with constant h > 0: the projectile tends to v_t = sqrt(m g / h) and never stops.
// Depth reached at time t (the tanh / coth solutions) and speed there.
double terminal_sink_depth(double m, double g, double h, double v0, double t);
double terminal_sink_speed(double m, double g, double h, double v0, double t);

}  // namespace gi::models
