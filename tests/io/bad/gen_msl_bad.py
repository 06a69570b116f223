# gen_msl_bad.py -- generates tests/io/bad/msl_*.msl from one valid base (run from this folder);
# prints the table rows pasted into tests/io/msl_test.c. Line numbers are found by searching the
# generated text, so they are not copied from the reader's output.
import sys
base = """begindynamicparameters
timescale onset offset level
enddynamicparameters
beginmuscle defaultmuscle
max_force 500
endmuscle
beginmuscle rf
beginpoints
0 0 0 segment femur
0 -0.1 0 segment tibia
endpoints
optimal_fiber_length 0.1
tendon_slack_length 0.2
endmuscle
"""
def ins(after, new):
    def f(L):
        i = L.index(after)
        return L[:i + 1] + new + L[i + 1:]
    return f
def rep(old, new):
    return lambda L: [new if l == old else l for l in L]
def drop(old):
    return lambda L: [l for l in L if l != old]
cases = [
 ("missing_l0", "no optimal_fiber_length anywhere -> DYN_ERR_MISSING at the muscle",
  drop("optimal_fiber_length 0.1"), "DYN_ERR_MISSING", "beginmuscle rf", "muscle rf: missing 'optimal_fiber_length'"),
 ("missing_f0", "no max_force (defaultmuscle does not give it either) -> DYN_ERR_MISSING",
  drop("max_force 500"), "DYN_ERR_MISSING", "beginmuscle rf", "missing 'max_force'"),
 ("model_5", "muscle_model 5 -> DYN_ERR_UNSUPPORTED at the keyword",
  ins("tendon_slack_length 0.2", ["muscle_model 5"]), "DYN_ERR_UNSUPPORTED", "muscle_model 5", "muscle model 5 not supported"),
 ("model_default_2", "muscle_model 2 inherited from defaultmuscle -> DYN_ERR_UNSUPPORTED at the defaultmuscle keyword",
  ins("max_force 500", ["muscle_model 2"]), "DYN_ERR_UNSUPPORTED", "muscle_model 2", "muscle model 2 not supported"),
 ("model_range", "muscle_model 11 -> DYN_ERR_VALUE",
  ins("tendon_slack_length 0.2", ["muscle_model 11"]), "DYN_ERR_VALUE", "muscle_model 11", "expected a muscle model 1 to 10, found 11"),
 ("dup_muscle", "muscle rf twice -> DYN_ERR_DUPLICATE at the second",
  lambda L: L + ["beginmuscle rf", "endmuscle"], "DYN_ERR_DUPLICATE", "beginmuscle rf@2", "muscle 'rf' defined twice"),
 ("dup_default", "two defaultmuscles -> DYN_ERR_DUPLICATE",
  lambda L: L + ["beginmuscle defaultmuscle", "endmuscle"], "DYN_ERR_DUPLICATE", "beginmuscle defaultmuscle@2", "defaultmuscle defined twice"),
 ("bad_number", "max_force 5OO (letter O) -> DYN_ERR_VALUE",
  rep("max_force 500", "max_force 5OO"), "DYN_ERR_VALUE", "max_force 5OO", "expected a number after 'max_force', found '5OO'"),
 ("neg_force", "max_force -3 -> DYN_ERR_VALUE",
  rep("max_force 500", "max_force -3"), "DYN_ERR_VALUE", "max_force -3", "out of range"),
 ("bad_pennation", "pennation_angle 95 -> DYN_ERR_VALUE",
  ins("tendon_slack_length 0.2", ["pennation_angle 95"]), "DYN_ERR_VALUE", "pennation_angle 95", "pennation_angle 95 is out of range"),
 ("undef_curve", "tendon_force_length_curve f3 never defined -> DYN_ERR_UNDEFINED",
  ins("tendon_slack_length 0.2", ["tendon_force_length_curve f3"]), "DYN_ERR_UNDEFINED", "tendon_force_length_curve f3", "uses f3, which is not defined"),
 ("undef_moving", "moving point f4(knee) with f4 undefined -> DYN_ERR_UNDEFINED",
  rep("0 -0.1 0 segment tibia", "f4(knee) -0.1 0 segment tibia"), "DYN_ERR_UNDEFINED", "f4(knee) -0.1 0 segment tibia", "a moving point uses f4"),
 ("short_point", "point with two coordinates -> DYN_ERR_VALUE",
  rep("0 0 0 segment femur", "0 0 segment femur"), "DYN_ERR_VALUE", "0 0 segment femur", "expected a number or f<N>(<gencoord>) for the point z coordinate of muscle rf, found 'segment'"),
 ("point_no_segment", "point without the segment keyword -> DYN_ERR_PARSE",
  rep("0 0 0 segment femur", "0 0 0 femur"), "DYN_ERR_PARSE", "0 0 0 femur", "expected 'segment <name>'"),
 ("point_junk", "junk after the segment name -> DYN_ERR_PARSE",
  rep("0 0 0 segment femur", "0 0 0 segment femur extra"), "DYN_ERR_PARSE", "0 0 0 segment femur extra", "found 'extra'"),
 ("bad_range_pair", "range pair without comma -> DYN_ERR_PARSE",
  rep("0 0 0 segment femur", "0 0 0 segment femur ranges 1 knee (10 20)"), "DYN_ERR_PARSE", "0 0 0 segment femur ranges 1 knee (10 20)", "(10 20)"),
 ("ranges_zero", "ranges 0 -> DYN_ERR_VALUE",
  rep("0 0 0 segment femur", "0 0 0 segment femur ranges 0"), "DYN_ERR_VALUE", "0 0 0 segment femur ranges 0", "found 0"),
 ("bad_format", "excitation_format wobbly -> DYN_ERR_VALUE",
  ins("tendon_slack_length 0.2", ["excitation_format wobbly"]), "DYN_ERR_VALUE", "excitation_format wobbly", "found 'wobbly'"),
 ("gcv_few", "gcv_spline excitation with 3 points -> DYN_ERR_VALUE at beginexcitation",
  ins("tendon_slack_length 0.2", ["excitation_format gcv_spline", "beginexcitation time", "(0, 0)", "(0.1, 1)", "(0.2, 0)", "endexcitation"]), "DYN_ERR_VALUE", "beginexcitation time", "needs at least 6"),
 ("bad_exc_pair", "excitation pair (0.1 0.5) -> DYN_ERR_PARSE",
  ins("tendon_slack_length 0.2", ["beginexcitation time", "(0, 0)", "(0.1 0.5)", "endexcitation"]), "DYN_ERR_PARSE", "(0.1 0.5)", "expected '(x, y)'"),
 ("exc_twice", "two excitations in one muscle -> DYN_ERR_DUPLICATE",
  ins("tendon_slack_length 0.2", ["beginexcitation time", "(0, 0)", "(0.1, 1)", "endexcitation", "beginexcitation time", "(0, 0)", "(0.1, 1)", "endexcitation"]), "DYN_ERR_DUPLICATE", "beginexcitation time@2", "a second excitation"),
 ("curve_one_point", "active force-length curve with one point -> DYN_ERR_VALUE at its begin",
  ins("tendon_slack_length 0.2", ["beginactiveforcelengthcurve", "(1, 1)", "endactiveforcelengthcurve"]), "DYN_ERR_VALUE", "beginactiveforcelengthcurve", "active force-length curve of muscle rf has 1 point"),
 ("partial_pulse", "model 8 with onset only -> DYN_ERR_MISSING at the muscle",
  ins("tendon_slack_length 0.2", ["muscle_model 8", "onset 0.1"]), "DYN_ERR_MISSING", "beginmuscle rf", "missing offset"),
 ("pulse_reversed", "model 8 with offset before onset -> DYN_ERR_VALUE",
  ins("tendon_slack_length 0.2", ["muscle_model 8", "onset 0.3", "offset 0.1", "level 1"]), "DYN_ERR_VALUE", "beginmuscle rf", "is before onset"),
 ("unterminated_muscle", "muscle never closed -> DYN_ERR_PARSE at beginmuscle",
  drop("endmuscle") , "DYN_ERR_PARSE", "beginmuscle rf", "expected 'endmuscle' to close muscle defaultmuscle (line 5), found 'beginmuscle'"),
 ("unterminated_points", "points never closed -> DYN_ERR_PARSE at beginpoints",
  drop("endpoints"), "DYN_ERR_PARSE", "optimal_fiber_length 0.1", "expected a point line or 'endpoints' (beginpoints at line 9), found 'optimal_fiber_length'"),
 ("dyn_after_muscle", "begindynamicparameters after a muscle -> DYN_ERR_PARSE",
  lambda L: L + ["begindynamicparameters", "mass", "enddynamicparameters"], "DYN_ERR_PARSE", "mass", "must come before"),
 ("bad_curve_ref", "tendon_force_length_curve 3 (not f<N>) -> DYN_ERR_PARSE",
  ins("tendon_slack_length 0.2", ["tendon_force_length_curve 3"]), "DYN_ERR_PARSE", "tendon_force_length_curve 3", "expected a function name f<N> after 'tendon_force_length_curve', found '3'"),
]
rows = []
for name, comment, tf, code, marker, sub in cases:
    L = tf(base.strip("\n").split("\n"))
    body = ["# %s" % comment] + L
    if marker.startswith("@"):
        line = int(marker[1:])
    else:
        m, k = (marker.split("@") + ["1"])[:2]
        hits = [i + 1 for i, l in enumerate(body) if l == m]
        if len(hits) < int(k):
            sys.exit("marker not found: " + name)
        line = hits[int(k) - 1]
    fn = "msl_%s.msl" % name
    open(fn, "w").write("\n".join(body) + "\n")
    rows.append('    {"tests/io/bad/%s", %s, %d, "%s"},' % (fn, code, line, sub.replace('"', '\\"')))
print("\n".join(rows))
