"""Compares covgame's bifurcation outputs with AUTO-07p's (crosscheck.sh).

Tolerances, each with its reason:
- Hopf gamma: AUTO locates HB by secant iteration on the eigenvalue real
  part to EPSS = 1e-7 (c.rgame); covgame bisects to 1e-12 and the closed
  form is exact to ~1e-15. 1e-6 absolute.
- Period at the Hopf point: 2 pi / omega from the eigenvalues AUTO prints
  in its diagnostics with 6 significant digits; 2e-5 relative.
- Periods: AUTO's collocation (NTST = 60, NCOL = 4) is accurate to ~1e-8
  relative on these smooth orbits, shooting to ~1e-9. 1e-6 relative.
- Floquet multipliers: AUTO computes them from the collocation system's
  condensed monodromy and prints 6 significant digits; 1e-4 absolute.
"""
import csv
import re
import sys

stdout_path, covgame_dir, auto_path = sys.argv[1:4]
failures = []


def check(name, ours, theirs, tol):
    ok = abs(ours - theirs) <= tol
    print('%-38s covgame %.12g  AUTO %.12g  diff %.2e  tol %.1e  %s'
          % (name, ours, theirs, abs(ours - theirs), tol, 'ok' if ok else 'FAIL'))
    if not ok:
        failures.append(name)


text = open(stdout_path).read()
closed = float(re.search(r'closed form gamma_hopf = mu4/mu2 - 1 = ([0-9.eE+-]+)', text).group(1))
hopf = list(csv.DictReader(open(covgame_dir + '/hopf_points.csv')))
cycles = list(csv.DictReader(open(covgame_dir + '/cycle_branch.csv')))
auto = list(csv.DictReader(open(auto_path)))
auto_hopf = [r for r in auto if r['kind'] == 'hopf']
auto_cycles = [r for r in auto if r['kind'] == 'cycle']
if len(hopf) != 1 or len(auto_hopf) != 1:
    sys.exit('compare: expected one Hopf point each, got covgame %d, AUTO %d' % (len(hopf), len(auto_hopf)))
check('Hopf gamma (closed form)', closed, float(auto_hopf[0]['gamma']), 1e-6)
check('Hopf gamma (covgame bisection)', float(hopf[0]['gamma']), float(auto_hopf[0]['gamma']), 1e-6)
check('period at Hopf 2 pi / omega', float(hopf[0]['period_at_hopf']), float(auto_hopf[0]['period']),
      2e-5 * float(auto_hopf[0]['period']))
if len(auto_cycles) < 2:
    sys.exit('compare: AUTO returned %d user points on the periodic branch, expected 2' % len(auto_cycles))
for a in auto_cycles:
    g = float(a['gamma'])
    ours = min(cycles, key=lambda r: abs(float(r['gamma']) - g))
    if abs(float(ours['gamma']) - g) > 1e-6:
        failures.append('no covgame cycle at gamma %g' % g)
        continue
    T = float(a['period'])
    check('period at gamma %.6f' % g, float(ours['period']), T, 1e-6 * T)
    check('max nontrivial |mu| at gamma %.6f' % g, float(ours['max_nontrivial_multiplier']),
          float(a['max_nontrivial_multiplier']), 1e-4)
if failures:
    sys.exit('auto07p_crosscheck: FAIL: ' + ', '.join(failures))
print('auto07p_crosscheck: all comparisons passed')
