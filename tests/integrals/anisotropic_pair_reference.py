#!/usr/bin/python3
"""Reference pair integrals of elongated anisotropic Gaussians about a site p, 40 digits.

Writes tests/data/anisotropic_pair_reference.csv, read by
tests/integrals/anisotropic_gaussian_test.cc (SitePairIntegralsMatchDirectReference).
For a convex cell V outside the Gaussian's centre s and a site p in V, the four
pair integrals of the game,
  m = int phi, int (q - p) phi, m_hat = int |q - p|^2 phi, int (q - s) |q - p|^2 phi,
come from the central moments of orders 0..3 about s by the polar-coordinate
route of anisotropic_moments_reference.py (moments_polar, independent of the
library's whitening), shifted from s to p in 40-digit arithmetic. The shift
multiplies the quadrature's error by its condition number kappa (up to ~1e8
here), so each row is computed at two quadrature degrees and kept only when
every quantity agrees between them to 1e-17 of its scale (the test's scales),
far below the test's 1e-12.

The rows: eigenvalue ratios 1e2, 1e3, 1e4; four orientations of the major
axis; a random convex cell placed along the major or the minor axis at a
Mahalanobis distance of 3 or 10 from s; two sites per cell, the centroid and a
point 5% of the way from the cell's Mahalanobis-nearest point to the centroid
(where the shift from s is worst conditioned and the game takes the moments
about p).

Run: /usr/bin/python3 tests/integrals/anisotropic_pair_reference.py
     (--diagonal-only appends the diagonal rows to a table of the axis rows)
"""
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import anisotropic_moments_reference as base  # noqa: E402
import mpmath as mp  # noqa: E402

mp.mp.dps = 40


def whiten(cov, w):
    """L^{-1} w, Sigma = L L^T, in doubles (only to place the cells)."""
    a, b, c = cov[0][0], cov[0][1], cov[1][1]
    l00 = math.sqrt(a)
    l10 = b / l00
    l11 = math.sqrt(a * c - b * b) / l00
    zx = w[0] / l00
    return (zx, (w[1] - l10 * zx) / l11)


def nearest_on_polygon(poly, o):
    """The point of the polygon's boundary nearest to o, and its distance."""
    best, q0 = float("inf"), poly[0]
    n = len(poly)
    for k in range(n):
        ax, ay = poly[k]
        bx, by = poly[(k + 1) % n]
        ex, ey = bx - ax, by - ay
        t = max(0.0, min(1.0, ((o[0] - ax) * ex + (o[1] - ay) * ey) / (ex * ex + ey * ey)))
        qx, qy = ax + t * ex, ay + t * ey
        d = math.hypot(qx - o[0], qy - o[1])
        if d < best:
            best, q0 = d, (qx, qy)
    return q0, best


def inside(poly, o):
    n = len(poly)
    signs = set()
    for k in range(n):
        ax, ay = poly[k]
        bx, by = poly[(k + 1) % n]
        signs.add((bx - ax) * (o[1] - ay) - (by - ay) * (o[0] - ax) > 0)
    return len(signs) == 1


def place(shape, s, cov, direction, target):
    """The shape translated along `direction` from s so that its Mahalanobis distance is `target`."""
    def cell(dist):
        return [(s[0] + dist * direction[0] + x, s[1] + dist * direction[1] + y) for x, y in shape]

    def maha(dist):
        poly = cell(dist)
        if inside(poly, s):
            return 0.0
        z = [whiten(cov, (x - s[0], y - s[1])) for x, y in poly]
        return nearest_on_polygon(z, (0.0, 0.0))[1]

    lo, hi = 0.0, 1.0
    while maha(hi) < target:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if maha(mid) < target:
            lo = mid
        else:
            hi = mid
    return cell(hi)


def pair_integrals(m, rx, ry):
    """The four pair integrals about p = s + r from the central moments m (EXPONENTS layout)."""
    r2 = rx * rx + ry * ry
    hat = m[3] + m[5] - 2 * (rx * m[1] + ry * m[2]) + r2 * m[0]
    return [
        m[0],
        m[1] - rx * m[0],
        m[2] - ry * m[0],
        hat,
        m[6] + m[8] - 2 * (m[3] * rx + m[4] * ry) + r2 * m[1],
        m[7] + m[9] - 2 * (m[4] * rx + m[5] * ry) + r2 * m[2],
    ]


def scales(v, rx, ry):
    """The test's scale of each pair quantity: m, sqrt(m m_hat) twice, m_hat, and
    |r| m_hat + m_hat^{3/2} / sqrt(m) twice."""
    m, hat = v[0], v[3]
    first = mp.sqrt(m * hat)
    third = mp.sqrt(rx * rx + ry * ry) * hat + hat * mp.sqrt(hat / m)
    return [m, first, first, hat, third, third]


def write_rows(out, poly, s, cov, label):
    """Computes and writes the rows of one cell (two sites)."""
    coarse, _ = base.moments_polar(poly, s, cov, degree=4)
    fine, _ = base.moments_polar(poly, s, cov, degree=5)
    cx = sum(x for x, _ in poly) / len(poly)
    cy = sum(y for _, y in poly) / len(poly)
    z = [whiten(cov, (x - s[0], y - s[1])) for x, y in poly]
    z0, _ = nearest_on_polygon(z, (0.0, 0.0))
    # q0 = s + L z0 (back from the whitened frame).
    a, b, c = cov[0][0], cov[0][1], cov[1][1]
    l00 = math.sqrt(a)
    l10, l11 = b / l00, math.sqrt(a * c - b * b) / l00
    q0 = (s[0] + l00 * z0[0], s[1] + l10 * z0[0] + l11 * z0[1])
    sites = [(cx, cy), (q0[0] + 0.05 * (cx - q0[0]), q0[1] + 0.05 * (cy - q0[1]))]
    for p in sites:
        rx, ry = mp.mpf(p[0]) - mp.mpf(s[0]), mp.mpf(p[1]) - mp.mpf(s[1])
        u = pair_integrals(fine, rx, ry)
        v = pair_integrals(coarse, rx, ry)
        sc = scales(u, rx, ry)
        change = max(abs(x - y) / w for x, y, w in zip(u, v, sc))
        kappa = (fine[3] + fine[5] + 2 * abs(rx * fine[1] + ry * fine[2])
                 + (rx * rx + ry * ry) * fine[0]) / u[3]
        print(f"{label} m={mp.nstr(u[0], 3)} kappa={mp.nstr(kappa, 3)} "
              f"change={mp.nstr(change, 3)}", flush=True)
        if change > mp.mpf("1e-17"):
            raise RuntimeError("the polar quadrature has not converged")
        fields = [str(len(poly))]
        fields += [repr(x) for q in poly for x in q]
        fields += [repr(s[0]), repr(s[1]), repr(cov[0][0]), repr(cov[0][1]),
                   repr(cov[1][1]), repr(p[0]), repr(p[1])]
        fields += [mp.nstr(x, 25, min_fixed=1, max_fixed=0) for x in u]
        out.write(" ".join(fields) + "\n")
        out.flush()


def main(diagonal_only=False):
    """Writes the table; with diagonal_only, appends the diagonal rows to an
    existing table of the axis rows (the random draws of those are replayed)."""
    rng = random.Random(20261225)
    path = "tests/data/anisotropic_pair_reference.csv"
    with open(path, "a" if diagonal_only else "w") as out:
        if not diagonal_only:
            out.write("# generated by tests/integrals/anisotropic_pair_reference.py (mpmath, 40 digits)\n")
            out.write("# n x1 y1 ... xn yn sx sy Sxx Sxy Syy px py m fx fy m_hat sx_hat sy_hat\n")
            out.write("# f = int (q - p) phi, m_hat = int |q - p|^2 phi, s_hat = int (q - s) |q - p|^2 phi\n")
        s = (75.0, 75.0)
        # Along the axes: the whitened cell is stretched along the direction
        # orthogonal to (major) or towards (minor) the centre.
        for ratio in (1e2, 1e3, 1e4):
            for theta in (0.0, math.pi / 4, 2.1, -1.2):
                lam = rng.choice([15.0 ** 2, 30.0 ** 2, 60.0 ** 2])
                cov = base.covariance(lam, ratio, theta)
                major = (math.cos(theta), math.sin(theta))
                minor = (-math.sin(theta), math.cos(theta))
                for axis, direction in (("major", major), ("minor", minor)):
                    for target in (3.0, 10.0):
                        size = rng.uniform(8, 30)
                        shape = base.convex_hull(
                            [(rng.uniform(-size, size), rng.uniform(-size, size)) for _ in range(7)])
                        sign = rng.choice([-1.0, 1.0])
                        if diagonal_only:
                            continue
                        poly = place(shape, s, cov, (sign * direction[0], sign * direction[1]), target)
                        if inside(poly, s):
                            raise RuntimeError("the centre must lie outside the cell")
                        write_rows(out, poly, s, cov, f"ratio {ratio:g} theta {theta:.3f} {axis} t={target:g}")
        # Diagonally: along L (1, +-1) in the eigenframe, so that the whitened
        # cell, stretched along the minor axis, lies at 45 degrees to the
        # direction of the centre (its nearest point a corner, the frame's
        # normal between the eigen-directions).
        for ratio in (1e2, 1e3, 1e4):
            for theta in (0.0, math.pi / 4, 2.1, -1.2):
                lam = rng.choice([15.0 ** 2, 30.0 ** 2, 60.0 ** 2])
                cov = base.covariance(lam, ratio, theta)
                l1, l2 = math.sqrt(lam), math.sqrt(lam / ratio)
                for side in (1.0, -1.0):
                    ex, ey = l1, side * l2  # in the eigenframe
                    norm = math.hypot(ex, ey)
                    direction = ((ex * math.cos(theta) - ey * math.sin(theta)) / norm,
                                 (ex * math.sin(theta) + ey * math.cos(theta)) / norm)
                    target = rng.choice([3.0, 6.0])
                    size = rng.uniform(15, 40)
                    shape = base.convex_hull(
                        [(rng.uniform(-size, size), rng.uniform(-size, size)) for _ in range(7)])
                    poly = place(shape, s, cov, direction, target)
                    if inside(poly, s):
                        raise RuntimeError("the centre must lie outside the cell")
                    write_rows(out, poly, s, cov, f"ratio {ratio:g} theta {theta:.3f} diagonal {side:+g} t={target:g}")


if __name__ == "__main__":
    main(diagonal_only=len(sys.argv) > 1 and sys.argv[1] == "--diagonal-only")
