#!/usr/bin/python3
"""Reference moments of anisotropic Gaussians over convex polygons, 30 digits.

Writes tests/data/anisotropic_moments_reference.csv, read by
tests/integrals/anisotropic_gaussian_test.cc. Independent of the library's
whitening: each polygon is cut into vertical strips at its vertices' x; in a
strip the inner integral over y is the closed form of a truncated normal
(y | x is Gaussian with mean -P_xy x / P_yy and variance 1 / P_yy), and the
outer integral over x is mpmath's tanh-sinh quadrature at 30 digits, split
also at the centre and at +-1, 2, 4, 8 standard deviations of x.

Run: /usr/bin/python3 tests/integrals/anisotropic_moments_reference.py
"""
import math
import random

import mpmath as mp

mp.mp.dps = 30

# (a, b) exponent pairs of the moments, in the layout of PolygonMoments:
# m0; m1 x, y; m2 xx, xy, yy; m3 xxx, xxy, xyy, yyy.
EXPONENTS = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3)]


def truncated(lo, hi, nmax):
    """I_b = int_lo^hi t^b exp(-t^2/2) dt, b = 0..nmax."""
    r2 = mp.sqrt(2)
    # erfc in the tails: erf(hi) - erf(lo) would cancel to 0 for a far strip.
    if lo > 0:
        mass = mp.erfc(lo / r2) - mp.erfc(hi / r2)
    elif hi < 0:
        mass = mp.erfc(-hi / r2) - mp.erfc(-lo / r2)
    else:
        mass = mp.erf(hi / r2) - mp.erf(lo / r2)
    out = [mp.sqrt(mp.pi / 2) * mass]
    el, eh = mp.exp(-lo * lo / 2), mp.exp(-hi * hi / 2)
    out.append(el - eh)
    for b in range(2, nmax + 1):
        out.append((b - 1) * out[b - 2] - (hi ** (b - 1) * eh - lo ** (b - 1) * el))
    return out


def moments(poly, s, cov):
    """Central moments int_V (q-s)^alpha phi(q) dq, alpha in EXPONENTS."""
    a, b, c = (mp.mpf(v) for v in (cov[0][0], cov[0][1], cov[1][1]))
    det = a * c - b * b
    pxx, pxy, pyy = c / det, -b / det, a / det
    norm = 1 / (2 * mp.pi * mp.sqrt(det))
    w = [(mp.mpf(x) - mp.mpf(s[0]), mp.mpf(y) - mp.mpf(s[1])) for x, y in poly]
    n = len(w)
    edges = [(w[k], w[(k + 1) % n]) for k in range(n)]

    def y_range(x):
        ys = []
        for (x0, y0), (x1, y1) in edges:
            if x0 == x1:
                continue
            lo, hi = min(x0, x1), max(x0, x1)
            if lo <= x <= hi:
                ys.append(y0 + (y1 - y0) * (x - x0) / (x1 - x0))
        return min(ys), max(ys)

    def inner(x, ax, by):
        ylo, yhi = y_range(x)
        mu = -pxy * x / pyy
        sd = 1 / mp.sqrt(pyy)
        tl, th = (ylo - mu) / sd, (yhi - mu) / sd
        t = truncated(tl, th, 3)
        # y^by = (mu + sd t)^by, binomial expansion
        acc = mp.mpf(0)
        for k in range(by + 1):
            acc += mp.binomial(by, k) * mu ** (by - k) * sd ** k * t[k]
        # exp(-(pxx x^2 + 2 pxy x y + pyy y^2)/2) = exp(-(pxx - pxy^2/pyy) x^2 / 2) exp(-pyy (y-mu)^2/2)
        return norm * x ** ax * mp.exp(-(pxx - pxy * pxy / pyy) * x * x / 2) * sd * acc

    xs = sorted(set(x for x, _ in w))
    sdx = mp.sqrt(a)
    cuts = set(xs)
    for k in (0, 1, -1, 2, -2, 4, -4, 8, -8):
        x = k * sdx
        if xs[0] < x < xs[-1]:
            cuts.add(x)
    # Where the conditional mean line y = -P_xy x / P_yy crosses an edge, the
    # inner integral changes from ~0 to ~its full value over an x width of
    # about one conditional deviation over the slope difference: cut there.
    slope = -pxy / pyy
    sdy = 1 / mp.sqrt(pyy)
    for (x0, y0), (x1, y1) in edges:
        if x0 == x1:
            continue
        edge_slope = (y1 - y0) / (x1 - x0)
        if edge_slope == slope:
            continue
        x = (y0 - edge_slope * x0) / (slope - edge_slope)
        width = sdy / abs(slope - edge_slope)
        for k in (0, 0.5, 1, 2, 4, 8, 16, 32):
            for xc in (x - k * width, x + k * width):
                if xs[0] < xc < xs[-1]:
                    cuts.add(xc)
    cuts = sorted(cuts)
    out = []
    for ax, by in EXPONENTS:
        total = mp.mpf(0)
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            # 40 equal panels per strip at degree 8: far, thin densities make
            # the integrand peaked, and one tanh-sinh panel does not converge
            # there (seen as changes of 1e-5 between refinements).
            panels = [lo + (hi - lo) * k / 40 for k in range(41)]
            total += mp.quad(lambda x: inner(x, ax, by), panels, maxdegree=8)
        out.append(total)
    return out


def convex_hull(points):
    pts = sorted(points)
    def cross(o, p, q):
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def covariance(lambda_major, ratio, theta):
    """R(theta) diag(lambda_major, lambda_major / ratio) R(theta)^T, as doubles."""
    l1, l2 = lambda_major, lambda_major / ratio
    ct, st = math.cos(theta), math.sin(theta)
    a = l1 * ct * ct + l2 * st * st
    c = l1 * st * st + l2 * ct * ct
    b = (l1 - l2) * ct * st
    return [[a, b], [b, c]]


def main():
    rng = random.Random(20261219)
    rows = []
    ratios = [1.0, 10.0, 100.0, 1e3, 1e4]
    thetas = [0.0, math.pi / 2, math.pi / 4, 0.3, 2.1, -1.2]
    for ratio in ratios:
        for theta in thetas:
            # A cell of a 150 x 150 domain, a few tens across; the Gaussian
            # centre inside it, near it or a few major deviations away.
            cx, cy = rng.uniform(30, 120), rng.uniform(30, 120)
            size = rng.uniform(10, 40)
            pts = [(cx + rng.uniform(-size, size), cy + rng.uniform(-size, size)) for _ in range(7)]
            poly = convex_hull(pts)
            lam = rng.choice([15.0 ** 2, 30.0 ** 2, 60.0 ** 2])
            cov = covariance(lam, ratio, theta)
            for place in ("inside", "near", "far"):
                if place == "inside":
                    s = (sum(p[0] for p in poly) / len(poly), sum(p[1] for p in poly) / len(poly))
                elif place == "near":
                    s = (cx + 1.3 * size, cy - 0.4 * size)
                else:
                    s = (cx - 2.5 * size - 1.5 * math.sqrt(lam), cy + 0.7 * size)
                rows.append((poly, s, cov))
    with open("tests/data/anisotropic_moments_reference.csv", "w") as out:
        out.write("# generated by tests/integrals/anisotropic_moments_reference.py (mpmath, 30 digits)\n")
        out.write("# n x1 y1 ... xn yn sx sy Sxx Sxy Syy m0 m1x m1y m2xx m2xy m2yy m3xxx m3xxy m3xyy m3yyy\n")
        for poly, s, cov in rows:
            ref = moments(poly, s, cov)
            fields = [str(len(poly))]
            fields += [repr(v) for p in poly for v in p]
            fields += [repr(s[0]), repr(s[1]), repr(cov[0][0]), repr(cov[0][1]), repr(cov[1][1])]
            fields += [mp.nstr(v, 25, min_fixed=1, max_fixed=0) for v in ref]
            out.write(" ".join(fields) + "\n")
            out.flush()


def recompute(rows_to_fix):
    """Recomputes the given data rows of the table in place."""
    path = "tests/data/anisotropic_moments_reference.csv"
    lines = open(path).read().splitlines()
    data = [k for k, line in enumerate(lines) if not line.startswith("#")]
    for r in rows_to_fix:
        f = lines[data[r]].split()
        n = int(f[0])
        poly = [(float(f[1 + 2 * k]), float(f[2 + 2 * k])) for k in range(n)]
        s = (float(f[1 + 2 * n]), float(f[2 + 2 * n]))
        cov = [[float(f[3 + 2 * n]), float(f[4 + 2 * n])], [float(f[4 + 2 * n]), float(f[5 + 2 * n])]]
        ref = moments(poly, s, cov)
        lines[data[r]] = " ".join(f[: 6 + 2 * n] + [mp.nstr(v, 25, min_fixed=1, max_fixed=0) for v in ref])
        print(r, f[6 + 2 * n], "->", mp.nstr(ref[0], 25), flush=True)
        open(path, "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    import sys
    if len(sys.argv) > 1:
        recompute([int(a) for a in sys.argv[1:]])
    else:
        main()
