#!/usr/bin/env bash
# Learning curves of CIRL warm-started by behavioural cloning against the paper's random
# initialisation, from the learning_curves.csv of a `gainsched run` of cloned_cirl.yaml:
#
#   gainsched run examples/cstr_paper/cloned_cirl.yaml --out results/cloned_cirl
#   examples/cstr_paper/cloning_curves.sh results/cloned_cirl/learning_curves.csv 5.0 results/cloning_curves
#
# For every controller and seed: the evaluations after which the best training cost first is at
# or below THRESHOLD ("never" when it is not within the budget), written to
# OUT/evaluations_to_threshold.csv and summarised per controller (median, range, seeds that
# reached it); OUT/median_curves.csv is the median over seeds of the best cost against the
# evaluations, and OUT/learning_curves.png its plot (with gnuplot, when installed).
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: $0 LEARNING_CURVES_CSV THRESHOLD OUT_DIR" >&2
  exit 2
fi
curves=$1 threshold=$2 out=$3
mkdir -p "$out"

# controller,seed,batch,evaluations,best,...: the first evaluation count at or below the threshold.
awk -F, -v t="$threshold" '
  NR == 1 { next }
  { key = $1 "," $2; if (!(key in reached)) reached[key] = "never"
    if (reached[key] == "never" && $5 + 0 <= t + 0) reached[key] = $4 }
  END { print "controller,seed,evaluations_to_threshold"
        for (k in reached) print k "," reached[k] }' "$curves" |
  { IFS= read -r header; echo "$header"; sort -t, -k1,1 -k2,2n; } >"$out/evaluations_to_threshold.csv"

echo "evaluations to a best training cost <= $threshold:"
for controller in $(tail -n +2 "$out/evaluations_to_threshold.csv" | cut -d, -f1 | sort -u); do
  values=$(awk -F, -v c="$controller" '$1 == c && $3 != "never" { print $3 }' \
    "$out/evaluations_to_threshold.csv" | sort -n)
  seeds=$(awk -F, -v c="$controller" '$1 == c' "$out/evaluations_to_threshold.csv" | wc -l)
  reached=$(printf '%s\n' "$values" | grep -c . || true)
  if [ "$reached" -eq 0 ]; then
    echo "  $controller: reached by 0 of $seeds seeds"
    continue
  fi
  # The median over all seeds, a seed that never reached it counting as more than any that did.
  summary=$(printf '%s\n' "$values" | awk -v n="$seeds" '
    { v[NR] = $1 }
    END { m1 = int((n + 1) / 2); m2 = int(n / 2) + 1
          if (m2 > NR) median = "never"
          else if (n % 2 == 1) median = v[m1]
          else median = (v[m1] + v[m2]) / 2
          printf "median %s, range %s to %s", median, v[1], v[NR] }')
  echo "  $controller: $summary, reached by $reached of $seeds seeds"
done

# The median best cost over seeds after each batch (every seed has the same batches).
awk -F, 'NR > 1 { key = $1 "," $4; n[key]++; v[key, n[key]] = $5; if (!(key in seen)) { seen[key] = 1; order[++k] = key } }
  END { print "controller,evaluations,median_best"
        for (i = 1; i <= k; i++) { key = order[i]; m = n[key]
          for (a = 1; a <= m; a++) s[a] = v[key, a]
          for (a = 1; a <= m; a++) for (b = a + 1; b <= m; b++) if (s[b] < s[a]) { x = s[a]; s[a] = s[b]; s[b] = x }
          med = m % 2 ? s[(m + 1) / 2] : (s[m / 2] + s[m / 2 + 1]) / 2
          printf "%s,%.10g\n", key, med } }' "$curves" >"$out/median_curves.csv"

if command -v gnuplot >/dev/null 2>&1; then
  for controller in $(tail -n +2 "$out/median_curves.csv" | cut -d, -f1 | sort -u); do
    awk -F, -v c="$controller" '$1 == c { print $2, $3 }' "$out/median_curves.csv" \
      >"$out/median_$controller.dat"
  done
  plots=""
  for f in "$out"/median_*.dat; do
    name=$(basename "$f" .dat)
    plots="$plots${plots:+, }'$f' using 1:2 with lines linewidth 2 title '${name#median_}'"
  done
  gnuplot <<EOF
set terminal pngcairo size 800,500 noenhanced
set output '$out/learning_curves.png'
set xlabel 'evaluations (log scale)'
set ylabel 'best training cost (median over seeds)'
set logscale x
set grid
set yrange [4.5:10]
plot $plots, $threshold with lines dashtype 2 title 'threshold $threshold'
EOF
  rm -f "$out"/median_*.dat
  echo "figure: $out/learning_curves.png"
fi
