#include "models/cvode_vector2.hpp"

#include <algorithm>
#include <cmath>

namespace gi::models::detail {

namespace {

constexpr int kN = 2;

inline double* data(N_Vector v) {
  return NV_DATA_S(v);
}

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double* X = data(x);
  const double* Y = data(y);
  const double z0 = a * X[0] + b * Y[0], z1 = a * X[1] + b * Y[1];
  double* Z = data(z);
  Z[0] = z0, Z[1] = z1;
}

void constant(double c, N_Vector z) {
  data(z)[0] = data(z)[1] = c;
}

void product(N_Vector x, N_Vector y, N_Vector z) {
  const double z0 = data(x)[0] * data(y)[0], z1 = data(x)[1] * data(y)[1];
  data(z)[0] = z0, data(z)[1] = z1;
}

void divide(N_Vector x, N_Vector y, N_Vector z) {
  const double z0 = data(x)[0] / data(y)[0], z1 = data(x)[1] / data(y)[1];
  data(z)[0] = z0, data(z)[1] = z1;
}

void scale(double c, N_Vector x, N_Vector z) {
  const double z0 = c * data(x)[0], z1 = c * data(x)[1];
  data(z)[0] = z0, data(z)[1] = z1;
}

void absolute(N_Vector x, N_Vector z) {
  const double z0 = std::abs(data(x)[0]), z1 = std::abs(data(x)[1]);
  data(z)[0] = z0, data(z)[1] = z1;
}

void inverse(N_Vector x, N_Vector z) {
  const double z0 = 1.0 / data(x)[0], z1 = 1.0 / data(x)[1];
  data(z)[0] = z0, data(z)[1] = z1;
}

void add_constant(N_Vector x, double b, N_Vector z) {
  const double z0 = data(x)[0] + b, z1 = data(x)[1] + b;
  data(z)[0] = z0, data(z)[1] = z1;
}

double dot(N_Vector x, N_Vector y) {
  return data(x)[0] * data(y)[0] + data(x)[1] * data(y)[1];
}

double max_norm(N_Vector x) {
  return std::max(std::abs(data(x)[0]), std::abs(data(x)[1]));
}

double weighted_square_sum(N_Vector x, N_Vector w) {
  const double a = data(x)[0] * data(w)[0], b = data(x)[1] * data(w)[1];
  return a * a + b * b;
}

double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / kN);
}

double weighted_square_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  double sum = 0.0;
  for (int i = 0; i < kN; ++i)
    if (data(id)[i] > 0.0) {
      const double p = data(x)[i] * data(w)[i];
      sum += p * p;
    }
  return sum;
}

double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_mask(x, w, id) / kN);
}

double minimum(N_Vector x) {
  return std::min(data(x)[0], data(x)[1]);
}

void compare(double c, N_Vector x, N_Vector z) {
  const double z0 = std::abs(data(x)[0]) >= c ? 1.0 : 0.0;
  const double z1 = std::abs(data(x)[1]) >= c ? 1.0 : 0.0;
  data(z)[0] = z0, data(z)[1] = z1;
}

int linear_combination(int n, double* c, N_Vector* X, N_Vector z) {
  double z0 = c[0] * data(X[0])[0], z1 = c[0] * data(X[0])[1];
  for (int i = 1; i < n; ++i) z0 += c[i] * data(X[i])[0], z1 += c[i] * data(X[i])[1];
  data(z)[0] = z0, data(z)[1] = z1;
  return 0;
}

int scale_add_multi(int n, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const double x0 = data(x)[0], x1 = data(x)[1];
  for (int i = 0; i < n; ++i) {
    const double z0 = a[i] * x0 + data(Y[i])[0], z1 = a[i] * x1 + data(Y[i])[1];
    data(Z[i])[0] = z0, data(Z[i])[1] = z1;
  }
  return 0;
}

int dot_multi(int n, N_Vector x, N_Vector* Y, double* d) {
  for (int i = 0; i < n; ++i) d[i] = dot(x, Y[i]);
  return 0;
}

int linear_sum_array(int n, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < n; ++i) linear_sum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

int scale_array(int n, double* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < n; ++i) scale(c[i], X[i], Z[i]);
  return 0;
}

int const_array(int n, double c, N_Vector* Z) {
  for (int i = 0; i < n; ++i) constant(c, Z[i]);
  return 0;
}

int wrms_norm_array(int n, N_Vector* X, N_Vector* W, double* norms) {
  for (int i = 0; i < n; ++i) norms[i] = wrms_norm(X[i], W[i]);
  return 0;
}

int wrms_norm_mask_array(int n, N_Vector* X, N_Vector* W, N_Vector id, double* norms) {
  for (int i = 0; i < n; ++i) norms[i] = wrms_norm_mask(X[i], W[i], id);
  return 0;
}

int scale_add_multi_array(int nvec, int nsum, double* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  for (int j = 0; j < nvec; ++j)
    for (int i = 0; i < nsum; ++i) {
      const double z0 = a[i] * data(X[j])[0] + data(Y[i][j])[0];
      const double z1 = a[i] * data(X[j])[1] + data(Y[i][j])[1];
      data(Z[i][j])[0] = z0, data(Z[i][j])[1] = z1;
    }
  return 0;
}

int linear_combination_array(int nvec, int nsum, double* c, N_Vector** X, N_Vector* Z) {
  for (int j = 0; j < nvec; ++j) {
    double z0 = c[0] * data(X[0][j])[0], z1 = c[0] * data(X[0][j])[1];
    for (int i = 1; i < nsum; ++i) z0 += c[i] * data(X[i][j])[0], z1 += c[i] * data(X[i][j])[1];
    data(Z[j])[0] = z0, data(Z[j])[1] = z1;
  }
  return 0;
}

}  // namespace

N_Vector new_vector2(SUNContext ctx) {
  N_Vector v = N_VNew_Serial(kN, ctx);
  if (!v) return nullptr;
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = divide;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_mask;
  ops->nvmin = minimum;
  ops->nvcompare = compare;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
  ops->nvdotprodmulti = dot_multi;
  ops->nvlinearsumvectorarray = linear_sum_array;
  ops->nvscalevectorarray = scale_array;
  ops->nvconstvectorarray = const_array;
  ops->nvwrmsnormvectorarray = wrms_norm_array;
  ops->nvwrmsnormmaskvectorarray = wrms_norm_mask_array;
  ops->nvscaleaddmultivectorarray = scale_add_multi_array;
  ops->nvlinearcombinationvectorarray = linear_combination_array;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = minimum;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_mask;
  return v;
}

}  // namespace gi::models::detail
