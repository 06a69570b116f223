#!/usr/bin/env bash
# symbols.sh -- libdynsim.so exports exactly the public API: every function declared in
# c_api/*.h is a defined dynamic symbol, every defined dynamic symbol is declared there, and
# every declaration carries DYN_API (the export macro, c_api/dynsim.h).
# Usage: bash tests/install/symbols.sh path/to/libdynsim.so (from the repo root, as ctest does).
# Exit 0 pass, 1 fail, 77 skip (nm missing).
set -euo pipefail
so="$1"
command -v nm >/dev/null || { echo "skipped: nm (Debian binutils) is not installed"; exit 77; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

# declarations: top-level lines of the headers that begin a function declaration (a return type
# at column 0, then the first `dyn_name(` of the line); typedefs (callback types) excluded
grep -hE '^[A-Za-z].*\bdyn_[A-Za-z0-9_]+\(' c_api/*.h | grep -vE '^(typedef|#)' >"$tmp/decl_lines"
awk '{ if (match($0, /dyn_[A-Za-z0-9_]+\(/)) print substr($0, RSTART, RLENGTH - 1) }' \
  "$tmp/decl_lines" >"$tmp/declared.u"
while IFS= read -r line; do
  echo "FAIL: declared without DYN_API: $line"; fails=$((fails + 1))
done < <(grep -v '^DYN_API ' "$tmp/decl_lines")
sort -u "$tmp/declared.u" >"$tmp/declared"
nm -D --defined-only "$so" | awk '{print $NF}' | sort -u >"$tmp/exported"
nd=$(wc -l <"$tmp/declared"); ne=$(wc -l <"$tmp/exported")
# a parse that found nothing would make both directions vacuous
[ "$nd" -ge 50 ] || { echo "FAIL: only $nd declarations found in c_api/*.h"; fails=$((fails + 1)); }
missing=$(comm -23 "$tmp/declared" "$tmp/exported")
extra=$(comm -13 "$tmp/declared" "$tmp/exported")
[ -z "$missing" ] || { echo "FAIL: declared in c_api/*.h but not exported:"; echo "$missing"; fails=$((fails + 1)); }
[ -z "$extra" ] || { echo "FAIL: exported but not declared in c_api/*.h:"; echo "$extra"; fails=$((fails + 1)); }
echo "$nd functions declared, $ne symbols exported by $(basename "$so")"
[ $fails = 0 ] && echo "symbols.sh: all checks passed"
exit $((fails > 0))
