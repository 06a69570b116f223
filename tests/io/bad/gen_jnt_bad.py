# gen_jnt_bad.py -- generates tests/io/bad/jnt_*.jnt from one valid base (run from this folder);
# prints the table rows pasted into tests/io/jnt_test.c. Line numbers are found by searching the
# generated text, so they are not copied from the reader output.
import sys
base = """beginsegment ground
endsegment
beginsegment thigh
mass 7.76
masscenter 0 -0.17 0
endsegment
beginjoint hip
segments ground thigh
order t r3 r1 r2
axis1 1 0 0
axis2 0 1 0
axis3 0 0 1
tx constant 0
ty constant 0
tz constant 0
r1 constant 0
r2 constant 0
r3 function f1(hip_flexion)
endjoint
begingencoord hip_flexion
range -30 120
minrestraint f2
endgencoord
beginfunction f1
(-360,-360)
(360,360)
endfunction
beginfunction f2
(0, 0)
(90, 10)
endfunction
"""
cases = [
 # name, comment, transform(lines)->lines, code, marker text (line found by search in output), substring
 ("missing_dof", "joint without r2 -> DYN_ERR_MISSING at beginjoint",
  lambda L: [l for l in L if l != "r2 constant 0"], "DYN_ERR_MISSING", "beginjoint hip", "missing 'r2'"),
 ("undef_function", "r3 uses f9 which is never defined -> DYN_ERR_UNDEFINED at the r3 line",
  lambda L: [l.replace("f1(hip", "f9(hip") for l in L], "DYN_ERR_UNDEFINED", "r3 function f9(hip_flexion)", "f9"),
 ("undef_gencoord", "r3 uses gencoord hip_flex (misspelt) -> DYN_ERR_UNDEFINED at the r3 line",
  lambda L: [l.replace("f1(hip_flexion)", "f1(hip_flex)") for l in L], "DYN_ERR_UNDEFINED", "r3 function f1(hip_flex)", "gencoord 'hip_flex'"),
 ("undef_segment", "segments names thihg -> DYN_ERR_UNDEFINED at the segments line",
  lambda L: [l.replace("segments ground thigh", "segments ground thihg") for l in L], "DYN_ERR_UNDEFINED", "segments ground thihg", "segment 'thihg'"),
 ("dup_segment", "segment thigh defined twice -> DYN_ERR_DUPLICATE at the second beginsegment",
  lambda L: L[:6] + ["beginsegment thigh", "endsegment"] + L[6:], "DYN_ERR_DUPLICATE", "@8", "segment 'thigh' defined twice (first at line 4)"),
 ("dup_gencoord", "gencoord defined twice (second spelled hip-flexion, equal under the _ mapping of spec 1.6) -> DYN_ERR_DUPLICATE",
  lambda L: L + ["begingencoord hip-flexion", "endgencoord"], "DYN_ERR_DUPLICATE", "begingencoord hip-flexion", "gencoord 'hip-flexion' defined twice"),
 ("dup_dof", "tx given twice -> DYN_ERR_DUPLICATE at the second tx",
  lambda L: [l if l != "ty constant 0" else "tx constant 1" for l in L] , "DYN_ERR_DUPLICATE", "tx constant 1", "'tx' given twice"),
 ("zero_axis", "axis2 0 0 0 -> DYN_ERR_VALUE",
  lambda L: [l.replace("axis2 0 1 0", "axis2 0 0 0") for l in L], "DYN_ERR_VALUE", "axis2 0 0 0", "zero vector"),
 ("missing_axis", "a rotation is a function but axis1 is absent -> DYN_ERR_MISSING at beginjoint",
  lambda L: [l for l in L if l != "axis1 1 0 0"], "DYN_ERR_MISSING", "beginjoint hip", "missing 'axis1'"),
 ("bad_number", "mass 7..76 -> DYN_ERR_VALUE with the token",
  lambda L: [l.replace("mass 7.76", "mass 7..76") for l in L], "DYN_ERR_VALUE", "mass 7..76", "expected a number after 'mass', found '7..76'"),
 ("short_inertia", "inertia with 2 numbers, then a keyword -> DYN_ERR_VALUE",
  lambda L: L[:5] + ["inertia 1 2"] + L[5:], "DYN_ERR_VALUE", "endsegment@2", "expected a number after 'inertia', found 'endsegment'"),
 ("bad_order", "order t r1 r1 r3 -> DYN_ERR_PARSE",
  lambda L: [l.replace("order t r3 r1 r2", "order t r1 r1 r3") for l in L], "DYN_ERR_PARSE", "order t r1 r1 r3", "permutation"),
 ("bad_dof", "tx fixed 0 -> DYN_ERR_PARSE",
  lambda L: [l.replace("tx constant 0", "tx fixed 0") for l in L], "DYN_ERR_PARSE", "tx fixed 0", "expected 'constant <value>' or 'function f<N>(<gencoord>)' after 'tx', found 'fixed'"),
 ("bad_funcref", "r3 function f1hip_flexion (no parentheses) -> DYN_ERR_PARSE",
  lambda L: [l.replace("f1(hip_flexion)", "f1hip_flexion") for l in L], "DYN_ERR_PARSE", "r3 function f1hip_flexion", "expected 'f<N>(<gencoord>)' after 'r3 function'"),
 ("unterminated", "segment block never closed -> DYN_ERR_PARSE at its beginsegment",
  lambda L: L[:3] + ["beginsegment shank", "mass 3"], "DYN_ERR_PARSE", "beginsegment shank", "expected 'endsegment'"),
 ("one_point", "function with one point -> DYN_ERR_VALUE at beginfunction",
  lambda L: L[:-3] + ["(0, 0)", "endfunction"], "DYN_ERR_VALUE", "beginfunction f2", "at least 2"),
 ("decreasing", "function x not increasing -> DYN_ERR_VALUE at the pair",
  lambda L: L[:-1] + ["(50, 3)", "endfunction"], "DYN_ERR_VALUE", "(50, 3)", "must increase"),
 ("bad_pair", "pair (90, ten) -> DYN_ERR_VALUE at the pair",
  lambda L: [l.replace("(90, 10)", "(90, ten)") for l in L], "DYN_ERR_VALUE", "(90, ten)", "two numbers"),
 ("bad_gravity", "gravity W -> DYN_ERR_VALUE",
  lambda L: ["gravity W"] + L, "DYN_ERR_VALUE", "gravity W", "found 'W'"),
 ("bad_function_name", "beginfunction g2 -> DYN_ERR_PARSE",
  lambda L: [l.replace("beginfunction f2", "beginfunction g2") for l in L], "DYN_ERR_PARSE", "beginfunction g2", "expected a function name f<N> after 'beginfunction', found 'g2'"),
 ("undef_restraint", "minrestraint f7 undefined -> DYN_ERR_UNDEFINED at its line",
  lambda L: [l.replace("minrestraint f2", "minrestraint f7") for l in L], "DYN_ERR_UNDEFINED", "minrestraint f7", "minrestraint f7"),
 ("unterminated_if", "#if without #endif -> DYN_ERR_PREPROC at the #if",
  lambda L: L[:9] + ["#ifdef SOMETHING"] + L[9:], "DYN_ERR_PREPROC", "#ifdef SOMETHING", "#endif"),
 ("bad_brace", "mass {7.76 *} -> DYN_ERR_PREPROC",
  lambda L: [l.replace("mass 7.76", "mass {7.76 *}") for l in L], "DYN_ERR_PREPROC", "mass {7.76 *}", "{7.76 *}"),
 ("no_segment", "only a function, no segment -> DYN_ERR_MISSING, line 0",
  lambda L: L[-4:], "DYN_ERR_MISSING", "@0", "no segment"),
 ("missing_segments", "joint without segments line -> DYN_ERR_MISSING at beginjoint",
  lambda L: [l for l in L if not l.startswith("segments")], "DYN_ERR_MISSING", "beginjoint hip", "missing 'segments"),
]
ext = sys.argv[1] if len(sys.argv) > 1 else "jnt"
rows = []
for name, comment, tf, code, marker, sub in cases:
    L = tf(base.strip("\n").split("\n"))
    body = ["# %s" % comment] + L
    if marker.startswith("@"):
        line = int(marker[1:])
    else:
        m, k = (marker.split("@") + ["1"])[:2]
        hits = [i + 1 for i, l in enumerate(body) if l == m]
        if len(hits) < int(k): print("FAIL", name, file=sys.stderr)
        line = hits[int(k) - 1]
    fn = "jnt_%s.jnt" % name
    open(fn, "w").write("\n".join(body) + "\n")
    rows.append('    {"tests/io/bad/%s", %s, %d, "%s"},' % (fn, code, line, sub.replace('"', '\\"')))
print("\n".join(rows))
