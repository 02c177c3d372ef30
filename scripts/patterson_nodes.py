#!/usr/bin/env python3
"""Nodes and weights of the Gauss-Kronrod-Patterson sequence 10 -> 21 -> 43 -> 87 on [-1, 1],
printed as the C++ arrays of models/quadrature.hpp (34 digits).

Each rule is the previous one's nodes plus the zeros of the monic polynomial q orthogonal to
x^k K(x) for every k below its degree, K the previous nodes' polynomial (Kronrod 1964,
Patterson 1968); the weights solve the moment equations. Every rule is checked: real nodes
inside (-1, 1), positive weights, exact to degree 3n + 1 (n the previous rule's points).
Needs mpmath; runs in ~15 s:  python3 scripts/patterson_nodes.py
"""
import mpmath as mp

mp.mp.dps = 250  # the monomial-basis systems at degree 130 need the headroom


def poly_from_roots(roots):
    c = [mp.mpf(1)]  # lowest coefficient first
    for r in roots:
        n = [mp.mpf(0)] * (len(c) + 1)
        for i, ci in enumerate(c):
            n[i + 1] += ci
            n[i] -= r * ci
        c = n
    return c


def moment(k):  # ∫_{-1}^{1} x^k dx
    return mp.mpf(0) if k % 2 else mp.mpf(2) / (k + 1)


def extend(nodes, new):
    """The `new` nodes that extend `nodes`."""
    K = poly_from_roots(nodes)
    A = mp.matrix(new, new)
    b = mp.matrix(new, 1)
    for k in range(new):
        for j in range(new):
            A[k, j] = sum(Ki * moment(i + j + k) for i, Ki in enumerate(K))
        b[k] = -sum(Ki * moment(i + new + k) for i, Ki in enumerate(K))
    q = list(mp.lu_solve(A, b)) + [mp.mpf(1)]
    roots = mp.polyroots(q[::-1], maxsteps=2000, extraprec=2000)
    for r in roots:
        assert abs(mp.im(r)) < mp.mpf(10) ** -100 and abs(mp.re(r)) < 1, r
    return sorted(mp.re(r) for r in roots)


def weights(nodes):
    n = len(nodes)
    A = mp.matrix(n, n)
    b = mp.matrix(n, 1)
    for k in range(n):
        for j in range(n):
            A[k, j] = nodes[j] ** k
        b[k] = moment(k)
    return list(mp.lu_solve(A, b))


def check(rule, w, degree):
    assert all(wi > 0 for wi in w)
    worst = max(abs(sum(wi * xi**k for wi, xi in zip(w, rule)) - moment(k))
                for k in range(degree + 1))
    assert worst < mp.mpf(10) ** -200, worst


legendre10 = mp.taylor(lambda x: mp.legendre(10, x), 0, 10)
gauss10 = sorted(mp.re(r) for r in mp.polyroots(legendre10[::-1], maxsteps=500, extraprec=500))
new21 = extend(gauss10, 11)
k21 = sorted(gauss10 + new21)
new43 = extend(k21, 22)
p43 = sorted(k21 + new43)
new87 = extend(p43, 44)
p87 = sorted(p43 + new87)
w21, w43, w87 = weights(k21), weights(p43), weights(p87)
check(k21, w21, 31)
check(p43, w43, 64)
check(p87, w87, 130)


def weight_at(rule, w, x):
    return next(wi for xi, wi in zip(rule, w) if abs(xi - x) < mp.mpf(10) ** -100)


def positive(xs):
    return sorted((x for x in xs if x > 0), reverse=True)


def emit(name, values):
    body = ",\n    ".join(mp.nstr(v, 34, strip_zeros=False) for v in values)
    print(f"inline constexpr std::array<double, {len(values)}> {name} = {{\n    {body}}};")


zero = mp.mpf(0)
emit("patterson43_x", positive(new43))
emit("patterson43_w_kronrod", [weight_at(p43, w43, x) for x in positive(k21) + [zero]])
emit("patterson43_w_new", [weight_at(p43, w43, x) for x in positive(new43)])
emit("patterson87_x", positive(new87))
emit("patterson87_w_kronrod", [weight_at(p87, w87, x) for x in positive(k21) + [zero]])
emit("patterson87_w_43", [weight_at(p87, w87, x) for x in positive(new43)])
emit("patterson87_w_new", [weight_at(p87, w87, x) for x in positive(new87)])
