#!/usr/bin/env bash
# A params fibre-length line for one muscle sets that muscle only: every other muscle keeps its
# static-equilibrium fibre length (before this fix they started at 0 m). Checked on the first
# row of forward.mot: rect_fem equals the line's 0.08 m, and the six others equal, to the
# printed digits, a run without the line (same model, same pose, same equilibrium solver).
set -u
cli="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0
sed -e "s|^joint_file .*|joint_file $PWD/models/kick/kick.jnt|" \
    -e "s|^muscle_file .*|muscle_file $PWD/data/kick_guess.msl|" \
    -e "s|^end_time .*|end_time 0.02|" data/params_forward.txt > "$tmp/base.txt"
{ cat "$tmp/base.txt"; echo "rect_fem 0.0 0.08"; } > "$tmp/one.txt"
mkdir -p "$tmp/a" "$tmp/b"
"$cli" run "$tmp/base.txt" --out-dir "$tmp/a" --quiet || { echo "FAIL: base run"; exit 1; }
"$cli" run "$tmp/one.txt" --out-dir "$tmp/b" --quiet || { echo "FAIL: run with rect_fem line"; exit 1; }
# name=value of every *_fib_len column of the first data row of a .mot
first_fib() {
  awk '/^endheader/{h=1; next} NF==0{next} h==1{for(i=1;i<=NF;i++) n[i]=$i; h=2; next}
       h==2{for(i=1;i<=NF;i++) if (n[i] ~ /_fib_len$/) print n[i], $i; exit}' "$1"
}
first_fib "$tmp/a/forward.mot" > "$tmp/a.txt"
first_fib "$tmp/b/forward.mot" > "$tmp/b.txt"
[ "$(wc -l < "$tmp/a.txt")" -ge 2 ] || { echo "FAIL: no fibre-length columns"; exit 1; }
while read -r name va; do
  vb=$(awk -v n="$name" '$1==n{print $2}' "$tmp/b.txt")
  if [ "$name" = "rect_fem_fib_len" ]; then
    awk -v v="$vb" 'BEGIN{exit !(v > 0.08 - 1e-9 && v < 0.08 + 1e-9)}' ||
      { echo "FAIL: rect_fem fibre length $vb, expected 0.08"; fails=$((fails+1)); }
  elif [ "$va" != "$vb" ]; then
    echo "FAIL: $name = $vb with the rect_fem line, $va without"; fails=$((fails+1))
  fi
done < "$tmp/a.txt"
echo "fibre-length init of one muscle: $fails failures"
[ "$fails" -eq 0 ]
