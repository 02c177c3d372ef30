#pragma once
// Adaptive Gauss–Kronrod (10/21) quadrature: the workhorse of the depth-space solver
// for integrals without a closed form. Pure, header-only, no allocation for the
// common case (a fixed-size interval stack).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace gi::models {

struct QuadratureResult {
  double value = 0.0;
  double error = 0.0;  // estimated absolute error
  int evaluations = 0;
  bool converged = true;
};

namespace detail {
// Kronrod 21-point abscissae (positive half, descending, then the centre) and weights, and the
// Gauss 10-point weights of the odd-indexed abscissae (QUADPACK's qk21 values, recomputed to 34
// digits as the zeros of the Stieltjes polynomial E_11 and the moment equations).
inline constexpr std::array<double, 11> kronrod21_x = {0.9956571630258080807355272806890028,
                                                       0.9739065285171717200779640120844521,
                                                       0.9301574913557082260012071800595083,
                                                       0.865063366688984510732096688423493,
                                                       0.7808177265864168970637175783450424,
                                                       0.6794095682990244062343273651148736,
                                                       0.5627571346686046833390000992726941,
                                                       0.4333953941292471907992659431657842,
                                                       0.2943928627014601981311266031038656,
                                                       0.14887433898163121088482600112972,
                                                       0.0};
inline constexpr std::array<double, 11> kronrod21_w = {
    0.01169463886737187427806439606219205, 0.03255816230796472747881897245938976,
    0.05475589657435199603138130024458018, 0.07503967481091995276704314091619001,
    0.09312545458369760553506546508336634, 0.109387158802297641899210590325805,
    0.1234919762620658510779581098310742,  0.1347092173114733259280540017717068,
    0.1427759385770600807970942731387171,  0.147739104901338491374841515972068,
    0.1494455540029169056649364683898212};
inline constexpr std::array<double, 5> gauss10_w = {
    0.06667134430868813759356880989333179, 0.1494513491505805931457763396576973,
    0.2190863625159820439955349342281632, 0.2692667193099963550912269215694694,
    0.2955242247147528701738929946513383};

// QUADPACK's error heuristic: |K - G| scaled by the integrand's variation, which is far closer
// to the true error of the Kronrod rule than |K - G| itself.
inline double kronrod_error(double k_minus_g, double asc) {
  double error = std::abs(k_minus_g);
  if (asc != 0.0 && error != 0.0) {
    const double x = 200.0 * error / asc;
    error = asc * std::min(1.0, x * std::sqrt(x));  // x^1.5
  }
  return error;
}

// Patterson's extensions of that rule (Math. Comp. 22, 1968; QUADPACK's QNG): the 43-point rule
// adds 22 nodes to the 21 Kronrod ones and is exact to degree 64, the 87-point rule adds 44 more
// and is exact to degree 130. Positive halves, descending, and the weights of every node of each
// rule (the Kronrod nodes' new weights end with the centre's). Computed to 34 digits with mpmath
// (scripts/patterson_nodes.py: each extension's nodes are the zeros of the polynomial orthogonal
// to every lower power times the previous nodes' polynomial, the weights the moment equations).
inline constexpr std::array<double, 11> patterson43_x = {
    0.9993333609019320813940993239199108, 0.9874334029080888697959614783812087,
    0.9548079348142662992579192002904726, 0.9001486957483282936250994940690916,
    0.8251983149831141508470667325885200, 0.7321483889893049826123548487554614,
    0.6228479705377252386411591203443226, 0.4994795740710564999522148854997554,
    0.3649016613465807680439895485026440, 0.2222549197766012964982609280662124,
    0.07465061746138332204391443579650590};
inline constexpr std::array<double, 11> patterson43_w_kronrod = {
    0.005768556059769796184184327908654614, 0.01629673428966656492428197461766251,
    0.02737189059324884208127606928915106,  0.03752287612086950146161379589811462,
    0.04656082691042883074333915443382358,  0.05469490205825544214721268546500480,
    0.06174499520144256449624033603088324,  0.06735541460947808607555316630217449,
    0.07138726726869339776855911442551602,  0.07387019963239395343214069525136712,
    0.0747221475174030055944251682804227};
inline constexpr std::array<double, 11> patterson43_w_new = {
    0.001844477640212414100389106552965158, 0.01079868958589165174046540674129320,
    0.02189536386779542810252312307514930,  0.03259746397534568944388222252613709,
    0.04216313793519181184762792432795519,  0.05074193960018457778018902009208398,
    0.05837939554261924837547536933020631,  0.06474640495144588554468925951751087,
    0.06956619791235648452863331503840487,  0.07282444147183320815093953519284184,
    0.07450775101417511827357181384288879};
inline constexpr std::array<double, 22> patterson87_x = {
    0.9999029772627292344905298305915816, 0.9979898959866787454274963223659596,
    0.9921754978606872228085233522514250, 0.9813581635727127735719169416238937,
    0.9650576238583846191282841106079258, 0.9431676131336705968164166345074261,
    0.9158064146855072095918264307200503, 0.8832216577713165013721175487441631,
    0.8457107484624156666059020115048546, 0.8035576580352309827887394749809637,
    0.7570057306854955583289427934320205, 0.7062732097873218198240942747408401,
    0.6515894665011779225344222050167360, 0.5932233740579610888752737703491445,
    0.5314936059708319322852689485626711, 0.4667636230420228448719667816592698,
    0.3994248478592188047321016658179234, 0.3298748771061882882650533718245974,
    0.2585035592021615518022809754290252, 0.1856953965683466520159171411676060,
    0.1118422131799074681723983592413623, 0.03735212339461987081499816543770361};
inline constexpr std::array<double, 11> patterson87_w_kronrod = {
    0.002884872430211530501334156248695147, 0.008148377384149172900002878448189545,
    0.01368594602271270188895003527312774,  0.01876143820156282224393505900379357,
    0.02328041350288831112340929103040425,  0.02734745105005228616158282974128343,
    0.03087249761171335867546639412644163,  0.03367770731163793004658105695758782,
    0.03569363363941877071935135545704373,  0.03693509982042790761458958674249879,
    0.03736107376267902341032124176659916};
inline constexpr std::array<double, 11> patterson87_w_43 = {
    0.0009152833452022413608433925499478471, 0.005399280219300471367738743391053247,
    0.01094767960111893113432782685680791,   0.01629873169678733526266570322328014,
    0.02108156888920383511243306018819000,   0.02537096976925382724346799983171012,
    0.02918969775647575250144615408491961,   0.03237320246720278968578819488959546,
    0.03478309895036514275078199794959642,   0.03641222073135178756280116368757711,
    0.03725387550304770853959200119122649};
inline constexpr std::array<double, 22> patterson87_w_new = {
    0.0002741455637620723500165270928808305, 0.001807124155057942948341311753254350,
    0.004096869282759164864458070683479784,  0.006758290051847378699816577897423919,
    0.009549957672201646536053581325377440,  0.01232944765224485369462663996377955,
    0.01501044734638895237669728604194312,   0.01754896798624319109966535292590015,
    0.01993803778644088820227819273071406,   0.02219493596101228679633210295949933,
    0.02433914712600080547036064704145429,   0.02637450541483920724150378655261510,
    0.02828691078877120065996800298796032,   0.03005258112809269532252111034734116,
    0.03164675137143992940458605107888279,   0.03305041341997850329078594486268900,
    0.03425509970422606178708282104682077,   0.03526241266015668103378271799842841,
    0.03607698962288870118550031800389473,   0.03669860449845609449801804744109414,
    0.03712054926983257611411995841359903,   0.03733422875193504032123544909469813};

// The sequence 21 -> 43 -> 87 on one interval, each rule reusing every evaluation of the one
// before, stopping at the first whose error estimate (QUADPACK's heuristic applied to its
// difference from the previous rule) meets the tolerance. For smooth integrands that the
// 21-point rule resolves but its Gauss pair cannot vouch for, this costs 22 or 66 evaluations
// where a bisection costs 42 or more. At most `max_points` points (21, 43 or 87); a negative
// tolerance never stops early (the tests use that to reach one rule).
struct Progressive {
  double value = 0.0, error = 0.0;
  int evaluations = 0;
};
inline double rule_asc(double mean, double w_centre, double f_centre, const double* w,
                       const double* f_minus, const double* f_plus, int n) {
  double asc = w_centre * std::abs(f_centre - mean);
  for (int j = 0; j < n; ++j)
    asc += w[j] * (std::abs(f_minus[j] - mean) + std::abs(f_plus[j] - mean));
  return asc;
}
// f at c ∓ r x_j for the n nodes x (positive halves), and at c itself when `centre` is given.
template <class F>
void sample_pairs(F& f, double c, double r, const double* x, int n, double* minus, double* plus,
                  double* centre = nullptr) {
  for (int j = 0; j < n; ++j) {
    const double dx = r * x[j];
    minus[j] = f(c - dx);
    plus[j] = f(c + dx);
  }
  if (centre) *centre = f(c);
}
// Σ w_j (f(c - r x_j) + f(c + r x_j)).
inline double pair_sum(const double* w, const double* minus, const double* plus, int n) {
  double sum = 0.0;
  for (int j = 0; j < n; ++j) sum += w[j] * (minus[j] + plus[j]);
  return sum;
}

// The 21-point Gauss–Kronrod rule on [c - r, c + r]: its values (kept for the extensions), its
// sum K (the integral is K r), the 10-point Gauss sum G and the error estimate.
struct Kronrod21Stage {
  std::array<double, 10> minus, plus;  // f(c - r x_j), f(c + r x_j)
  double centre = 0.0, k = 0.0, g = 0.0, error = 0.0;
};
template <class F>
Kronrod21Stage kronrod21_stage(F& f, double c, double r) {
  Kronrod21Stage s;
  sample_pairs(f, c, r, kronrod21_x.data(), 10, s.minus.data(), s.plus.data(), &s.centre);
  s.k = kronrod21_w[10] * s.centre;  // the 10-point Gauss rule has no centre node
  for (int j = 0; j < 10; ++j) {
    const double pair = s.minus[std::size_t(j)] + s.plus[std::size_t(j)];
    s.k += kronrod21_w[std::size_t(j)] * pair;
    if (j % 2 == 1) s.g += gauss10_w[std::size_t(j / 2)] * pair;
  }
  const double asc = rule_asc(0.5 * s.k, kronrod21_w[10], s.centre, kronrod21_w.data(),
                              s.minus.data(), s.plus.data(), 10);
  s.error = kronrod_error((s.k - s.g) * r, asc * std::abs(r));
  return s;
}
template <class F>
inline void kronrod21(F&& f, double a, double b, double& value, double& error) {
  const double r = 0.5 * (b - a);
  const auto s = kronrod21_stage(f, 0.5 * (a + b), r);
  value = s.k * r;
  error = s.error;
}

template <class F>
Progressive progressive_rule(F&& f, double a, double b, double tol_rel, double tol_abs,
                             int max_points = 87) {
  const double c = 0.5 * (a + b), r = 0.5 * (b - a);
  auto accept = [&](double value, double error) {
    return error <= std::max(tol_abs, tol_rel * std::abs(value)) || !std::isfinite(value);
  };
  const auto k21_stage = kronrod21_stage(f, c, r);
  const auto& km = k21_stage.minus;
  const auto& kp = k21_stage.plus;
  const double f_centre = k21_stage.centre, k21 = k21_stage.k;
  Progressive out{k21 * r, k21_stage.error, 21};
  if (accept(out.value, out.error) || max_points < 43) return out;

  // 43 points: 22 more.
  std::array<double, 11> m43, p43;
  sample_pairs(f, c, r, patterson43_x.data(), 11, m43.data(), p43.data());
  const auto& w43k = patterson43_w_kronrod;
  const double s43 = w43k[10] * f_centre + pair_sum(w43k.data(), km.data(), kp.data(), 10) +
                     pair_sum(patterson43_w_new.data(), m43.data(), p43.data(), 11);
  const double asc43 =
      rule_asc(0.5 * s43, w43k[10], f_centre, w43k.data(), km.data(), kp.data(), 10) +
      rule_asc(0.5 * s43, 0.0, 0.0, patterson43_w_new.data(), m43.data(), p43.data(), 11);
  out = {s43 * r, kronrod_error((s43 - k21) * r, asc43 * r), 43};
  if (accept(out.value, out.error) || max_points < 87) return out;

  // 87 points: 44 more.
  std::array<double, 22> m87, p87;
  sample_pairs(f, c, r, patterson87_x.data(), 22, m87.data(), p87.data());
  const auto& w87k = patterson87_w_kronrod;
  const double s87 = w87k[10] * f_centre + pair_sum(w87k.data(), km.data(), kp.data(), 10) +
                     pair_sum(patterson87_w_43.data(), m43.data(), p43.data(), 11) +
                     pair_sum(patterson87_w_new.data(), m87.data(), p87.data(), 22);
  const double asc87 =
      rule_asc(0.5 * s87, w87k[10], f_centre, w87k.data(), km.data(), kp.data(), 10) +
      rule_asc(0.5 * s87, 0.0, 0.0, patterson87_w_43.data(), m43.data(), p43.data(), 11) +
      rule_asc(0.5 * s87, 0.0, 0.0, patterson87_w_new.data(), m87.data(), p87.data(), 22);
  return {s87 * r, kronrod_error((s87 - s43) * r, asc87 * r), 87};
}

}  // namespace detail

// Integrates f over [a, b] until the estimated error is below max(abs_tol, rel_tol·|I|): first
// the 21 -> 43 -> 87 sequence on the whole interval, then, if that is not enough, bisecting the
// worst interval first with the 21-point Gauss–Kronrod rule (fewer evaluations than the
// 15-point one for the smooth integrands here: benchmarks.md). At most `max_intervals`
// subintervals.
template <class F>
QuadratureResult integrate_adaptive(F&& f, double a, double b, double rel_tol = 1e-13,
                                    double abs_tol = 0.0, int max_intervals = 64) {
  struct Piece {
    double a, b, value, error;
  };
  constexpr int capacity = 256;
  std::array<Piece, capacity> pieces;
  if (max_intervals > capacity) max_intervals = capacity;
  int n = 1;
  const auto first = detail::progressive_rule(f, a, b, rel_tol, abs_tol);
  pieces[0] = {a, b, first.value, first.error};
  QuadratureResult result;
  result.evaluations = first.evaluations;
  for (;;) {
    double total = 0.0, total_error = 0.0;
    int worst = 0;
    for (int i = 0; i < n; ++i) {
      total += pieces[i].value;
      total_error += pieces[i].error;
      if (pieces[i].error > pieces[worst].error) worst = i;
    }
    result.value = total;
    result.error = total_error;
    const double tol = std::max(abs_tol, rel_tol * std::abs(total));
    if (total_error <= tol || !std::isfinite(total)) break;
    if (n >= max_intervals) {
      result.converged = false;
      break;
    }
    const Piece p = pieces[worst];
    const double mid = 0.5 * (p.a + p.b);
    if (!(mid > p.a && mid < p.b)) {  // interval below floating-point resolution
      result.converged = false;
      break;
    }
    pieces[worst] = {p.a, mid, 0.0, 0.0};
    pieces[n] = {mid, p.b, 0.0, 0.0};
    detail::kronrod21(f, p.a, mid, pieces[worst].value, pieces[worst].error);
    detail::kronrod21(f, mid, p.b, pieces[n].value, pieces[n].error);
    result.evaluations += 42;
    ++n;
  }
  return result;
}

}  // namespace gi::models
