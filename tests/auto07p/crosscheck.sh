#!/usr/bin/env bash
# AUTO-07p cross-check of the reduced 1-D game (ctest: auto07p_crosscheck).
#   crosscheck.sh COVGAME_CLI
# 1. covgame bifurcate --reduced on [-1, 1], sigma = 0.5 (epsilon = 2):
#    Hopf gamma (bisection + closed form mu4/mu2 - 1), cycle branch by
#    shooting with Floquet multipliers.
# 2. AUTO-07p on the independent Fortran model rgame.f90: equilibrium
#    continuation in gamma, HB detection, periodic branch from HB with user
#    points at two gammas of covgame's cycle branch.
# 3. compare.py: Hopf gamma, periods and the nontrivial Floquet multiplier.
set -euo pipefail
cli=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if ! command -v auto-07p >/dev/null 2>&1; then
  echo "auto07p_crosscheck: FAIL: auto-07p not found; apt-get install auto-07p (scripts/setup.sh)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" bifurcate --reduced --interval -1 1 --sigma 0.5 --gamma 0.3:2 --cycle-steps 8 \
  --cycle-span 0.3 --no-plots --out "$work/covgame" > "$work/covgame.txt"
# Two gammas of covgame's branch: rows 3 and 7 (close to and farther from gamma_H).
gammas=$(awk -F, 'NR == 4 || NR == 8 { printf "%s%s", sep, $2; sep = "," }' "$work/covgame/cycle_branch.csv")
mkdir "$work/auto"
cp "$here/rgame.f90" "$here/c.rgame" "$here/rgame.auto" "$work/auto/"
(cd "$work/auto" && COVGAME_UZ_GAMMAS=$gammas auto-07p rgame.auto > auto.log 2>&1) || {
  echo "auto07p_crosscheck: FAIL: AUTO-07p run failed:" >&2
  tail -20 "$work/auto/auto.log" >&2
  exit 1
}
python3 "$here/compare.py" "$work/covgame.txt" "$work/covgame" "$work/auto/auto_results.csv"
