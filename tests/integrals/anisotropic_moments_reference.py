#!/usr/bin/python3
"""Reference moments of anisotropic Gaussians over convex polygons, 30 digits.

Writes tests/data/anisotropic_moments_reference.csv, read by
tests/integrals/anisotropic_gaussian_test.cc. Independent of the library's
whitening: each polygon is cut into vertical strips at its vertices' x; in a
strip the inner integral over y is the closed form of a truncated normal
(y | x is Gaussian with mean -P_xy x / P_yy and variance 1 / P_yy), and the
outer integral over x is mpmath's tanh-sinh quadrature at 30 digits, split
also at the centre and at +-1, 2, 4, 8 standard deviations of x.

Far rows (mass below 1e-6, the centre outside the cell) are then recomputed
by a second method, moments_polar (polar coordinates about the centre,
closed-form radial tails), which agrees with the strip quadrature to 1e-25
on the rows where both converge; below 1e-300 (out of double range) they are
written as 0.

Run: /usr/bin/python3 tests/integrals/anisotropic_moments_reference.py
     /usr/bin/python3 tests/integrals/anisotropic_moments_reference.py --far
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


def upper_gamma(k2, x):
    """Gamma(k2 / 2, x), the upper incomplete gamma at half-integer or integer k2 / 2 = 1 .. 5/2."""
    if k2 == 2:
        return mp.exp(-x)
    if k2 == 4:
        return (1 + x) * mp.exp(-x)
    half = mp.sqrt(mp.pi) * mp.erfc(mp.sqrt(x))
    g3 = mp.sqrt(x) * mp.exp(-x) + half / 2
    if k2 == 3:
        return g3
    return x * mp.sqrt(x) * mp.exp(-x) + 3 * g3 / 2  # k2 == 5


def moments_polar(poly, s, cov, degree=5):
    """The same moments by a second, independent route, for a centre s outside the polygon
    (the far tails, where the strip quadrature above does not converge).

    In polar coordinates about s, q - s = r u(t), u = (cos t, sin t), the moment
    int (q-s)^alpha phi is a signed sum over the edges of the triangles (s, v_k, v_k+1):
    int dt cos^a sin^b norm int_0^R(t) r^(n) exp(-Q(t) r^2 / 2) dr, n = a + b + 1,
    Q = u^T Sigma^-1 u, R(t) the distance to the edge along u. The radial integral is
    (1/2) (2/Q)^((n+1)/2) [Gamma((n+1)/2) - Gamma((n+1)/2, Q R^2 / 2)]; with s outside,
    the signed angular ranges cancel, so the Gamma((n+1)/2) parts sum to zero and only the
    upper incomplete gammas (no cancellation: each is a positive tail) remain. The angle
    integral is Gauss-Legendre (mpmath nodes) on panels graded around the direction of the
    edge's Mahalanobis-nearest point, where the tail is peaked. Returns the moments and
    the largest change from `degree` to `degree + 1` (twice the nodes), relative per entry.
    """
    a, b, c = (mp.mpf(v) for v in (cov[0][0], cov[0][1], cov[1][1]))
    det = a * c - b * b
    pxx, pxy, pyy = c / det, -b / det, a / det
    norm = 1 / (2 * mp.pi * mp.sqrt(det))
    w = [(mp.mpf(x) - mp.mpf(s[0]), mp.mpf(y) - mp.mpf(s[1])) for x, y in poly]
    n = len(w)
    winding = mp.mpf(0)
    gl = mp.calculus.quadrature.GaussLegendre(mp.mp)

    def integrate(deg):
        nodes = gl.calc_nodes(deg, mp.mp.prec)
        total = [mp.mpf(0)] * len(EXPONENTS)
        wind = mp.mpf(0)
        for k in range(n):
            (x0, y0), (x1, y1) = w[k], w[(k + 1) % n]
            t0 = mp.atan2(y0, x0)
            dt = mp.atan2(x0 * y1 - y0 * x1, x0 * x1 + y0 * y1)  # signed angle, |dt| < pi
            wind += dt
            if dt == 0:
                continue
            # The edge's line nhat . (q - s) = d.
            ex, ey = x1 - x0, y1 - y0
            length = mp.sqrt(ex * ex + ey * ey)
            nx, ny = ey / length, -ex / length
            d = nx * x0 + ny * y0
            # Mahalanobis-nearest point of the line: (q - s) = d Sigma nhat / (nhat^T Sigma nhat).
            sx, sy = a * nx + b * ny, b * nx + c * ny
            tstar = mp.atan2(sy, sx) if d > 0 else mp.atan2(-sy, -sx)
            dmaha = abs(d) / mp.sqrt(nx * sx + ny * sy)
            # Panels: the ends, and t* +- 2^j / dmaha (the peak's angular width ~ 1/dmaha).
            lo, hi = (t0, t0 + dt) if dt > 0 else (t0 + dt, t0)
            ts = mp.mpf(tstar)
            while ts < lo - mp.pi:
                ts += 2 * mp.pi
            while ts > hi + mp.pi:
                ts -= 2 * mp.pi
            cuts = {lo, hi}
            for j in range(-6, 8):
                for sign in (-1, 1):
                    for shift in (0, 2 * mp.pi, -2 * mp.pi):
                        tc = ts + shift + sign * mp.mpf(2) ** j / max(dmaha, mp.mpf(1))
                        if lo < tc < hi:
                            cuts.add(tc)
                if lo < ts < hi:
                    cuts.add(ts)
            cuts = sorted(cuts)
            for p_lo, p_hi in zip(cuts[:-1], cuts[1:]):
                half = (p_hi - p_lo) / 2
                mid = (p_hi + p_lo) / 2
                for xn, wn in nodes:
                    t = mid + half * xn
                    ct, st = mp.cos(t), mp.sin(t)
                    q = pxx * ct * ct + 2 * pxy * ct * st + pyy * st * st
                    radius = d / (nx * ct + ny * st)
                    x = q * radius * radius / 2
                    weight = wn * half * (1 if dt > 0 else -1)
                    tails = {k2: upper_gamma(k2, x) / 2 * (2 / q) ** (mp.mpf(k2) / 2) for k2 in (2, 3, 4, 5)}
                    for e, (ax, by) in enumerate(EXPONENTS):
                        total[e] -= weight * norm * ct ** ax * st ** by * tails[ax + by + 2]
        return total, wind

    first, wind = integrate(degree)
    if abs(wind) > mp.mpf(10) ** -20:
        raise ValueError("moments_polar: the centre must lie outside the polygon")
    second, _ = integrate(degree + 1)
    change = max(abs(u - v) / max(abs(v), mp.mpf(10) ** -300) for u, v in zip(first, second))
    return second, change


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


# Far rows: reference mass below this (the test's kFarMass) are recomputed by
# moments_polar; below DOUBLE_RANGE their moments are written as 0, the value
# a double can hold (the test then asks the library for underflow, not digits).
FAR_MASS = 1e-6
DOUBLE_RANGE = mp.mpf("1e-300")


def recompute_far():
    """Recomputes every far row (mass < FAR_MASS) of the table by moments_polar, in place.

    Each row's polar moments must agree between 96 and 192 Gauss-Legendre nodes
    per panel to 1e-20 of the largest entry of each order, else it stops.
    """
    path = "tests/data/anisotropic_moments_reference.csv"
    lines = open(path).read().splitlines()
    data = [k for k, line in enumerate(lines) if not line.startswith("#")]
    orders = [(0, 1), (1, 3), (3, 6), (6, 10)]
    for r, k in enumerate(data):
        f = lines[k].split()
        n = int(f[0])
        if float(f[6 + 2 * n]) >= FAR_MASS:
            continue
        poly = [(float(f[1 + 2 * j]), float(f[2 + 2 * j])) for j in range(n)]
        s = (float(f[1 + 2 * n]), float(f[2 + 2 * n]))
        cov = [[float(f[3 + 2 * n]), float(f[4 + 2 * n])], [float(f[4 + 2 * n]), float(f[5 + 2 * n])]]
        coarse, _ = moments_polar(poly, s, cov, degree=5)
        ref, _ = moments_polar(poly, s, cov, degree=6)
        if abs(ref[0]) < DOUBLE_RANGE:
            values = ["0.0"] * len(EXPONENTS)
        else:
            for lo, hi in orders:
                scale = max(abs(ref[e]) for e in range(lo, hi))
                change = max(abs(ref[e] - coarse[e]) for e in range(lo, hi)) / scale
                if change > mp.mpf("1e-20"):
                    raise RuntimeError(f"row {r}: the polar quadrature moved by {mp.nstr(change, 3)}")
            values = [mp.nstr(v, 25, min_fixed=1, max_fixed=0) for v in ref]
        lines[k] = " ".join(f[: 6 + 2 * n] + values)
        print(r, f[6 + 2 * n], "->", values[0], flush=True)
    open(path, "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    import sys
    if len(sys.argv) > 1 and sys.argv[1] == "--far":
        recompute_far()
    elif len(sys.argv) > 1:
        recompute([int(a) for a in sys.argv[1:]])
    else:
        main()
