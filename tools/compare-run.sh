#!/usr/bin/env bash
# Compare with: python3 tools/compare-results.py BASE_OUTDIR NEW_OUTDIR (numbers to 1e-12 relative).
# usage: tools/compare-run.sh BIN OUTDIR (OUTDIR absolute)  -- runs every shipped study and JSON commands
BIN=$1; OUT=$2; rm -rf $OUT; mkdir -p $OUT
cd "${REPO:-$(git -C "$(dirname "$0")" rev-parse --show-toplevel)}"
for s in studies/*/study.toml studies/*.toml; do
  n=$(echo $s | sed 's#studies/##; s#/study.toml##; s#\.toml##; s#/#_#g')
  if grep -q '^\[study\]\|^aircraft\s*=' $s; then
    timeout 600 $BIN run $s --out $OUT/run_$n > $OUT/run_$n.stdout 2> $OUT/run_$n.stderr; echo "run $n $?" >> $OUT/status
  fi
done
for a in studies/maewing1.toml studies/maewing2.toml studies/geri.toml studies/geri_schmidt.toml studies/maewing2_calibrated.toml; do
  n=$(basename $a .toml)
  for c in analyze flutter aero params; do
    timeout 300 $BIN $c $a --json > $OUT/${c}_$n.json 2> $OUT/${c}_$n.stderr; echo "$c $n $?" >> $OUT/status
  done
done
for a in studies/maewing1.toml studies/maewing2.toml studies/geri.toml; do
  n=$(basename $a .toml)
  for m in rigid elastic sea; do
    $BIN residues $a --output q_cb --inputs delta_1,delta_2 --model $m --json > $OUT/res_${m}_$n.json 2>&1; echo "res $m $n $?" >> $OUT/status
    $BIN tf $a --output q --input delta_1 --model $m --json > $OUT/tf_${m}_$n.json 2>&1; echo "tf $m $n $?" >> $OUT/status
    $BIN export $a --format json --model $m > $OUT/export_${m}_$n.json 2>&1; echo "export $m $n $?" >> $OUT/status
    $BIN response $a --models $m --input delta_1 --json > $OUT/response_${m}_$n.json 2>&1; echo "response $m $n $?" >> $OUT/status
  done
  $BIN sensitivity $a --of short_period.zeta,flutter.speed --range 30kt..200kt --json > $OUT/sens_$n.json 2>&1; echo "sens $n $?" >> $OUT/status
  $BIN trim $a --speeds 50kt..100kt --json > $OUT/trim_$n.json 2>&1; echo "trim $n $?" >> $OUT/status
done
