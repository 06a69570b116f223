/* preproc_test.c -- the preprocessor (docs/formats.md#preprocessing) and the lexer
 * (docs/formats.md#lexical-rules) of src/io. Each case names the rule it covers. Expected values
 * are written by hand from the rule (e.g. printf("%lf") of 0.3229 * 75 is "24.217500"). Fixtures:
 * tests/io/good/pp/ (README). */
#include <stdlib.h>

#include "check.h"
#include "io/io_internal.h"

#define PP DYN_LEX_PREPROCESS

static int open_s(dyn_lexer *lx, const char *text, int flags, dyn_error *err) {
  return dyn_lex_open_string(lx, "mem.jnt", text, strlen(text), flags, err);
}

/* next token must be `want` on original line `line` */
#define EXPECT_TOK(lx, want, ln)                                   \
  do {                                                             \
    const char *t_ = dyn_lex_next(lx);                             \
    CHECK(t_ != NULL);                                             \
    if (t_) {                                                      \
      CHECK_STR_CONTAINS(t_, want);                                \
      CHECK(strlen(t_) == strlen(want));                           \
    }                                                              \
    CHECK(dyn_lex_line(lx) == (ln));                               \
  } while (0)

static void test_comments(void) {
  dyn_lexer lx;
  dyn_error err;
  /* C comments spanning lines keep line numbers; // to end of line */
  CHECK_STATUS(open_s(&lx, "a /* x\n y */ b // c d\n  e\n", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "a", 1);
  EXPECT_TOK(&lx, "b", 2);
  EXPECT_TOK(&lx, "e", 3);
  CHECK(dyn_lex_next(&lx) == NULL);
  dyn_lex_close(&lx);
  /* '#' tokens skip the rest of their line (docs/formats.md#comments), also mid-line */
  CHECK_STATUS(open_s(&lx, "a #comment b\n# whole line\nc\n", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "a", 1);
  EXPECT_TOK(&lx, "c", 3);
  dyn_lex_close(&lx);
  /* raw mode: no preprocessing, '#' lines are still comments */
  CHECK_STATUS(open_s(&lx, "#define A 1\nA /* b */\n", DYN_LEX_RAW, &err), DYN_OK);
  EXPECT_TOK(&lx, "A", 2);
  EXPECT_TOK(&lx, "/*", 2);
  dyn_lex_close(&lx);
  /* unterminated comment: error at the line where it starts */
  CHECK_STATUS(open_s(&lx, "a\nb /* open\n\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "*/");
  CHECK_STR_CONTAINS(err.file, "mem.jnt");
  dyn_lex_close(&lx); /* no-op on a failed open */
}

static void test_define(void) {
  dyn_lexer lx;
  dyn_error err;
  /* object-like macros, rescanned; whole identifiers only; numbers not split */
  CHECK_STATUS(open_s(&lx,
                      "#define M 7.5\n#define N M\n#define knee KNEE\n#define e5 BAD\n"
                      "mass N knee_angle knee 1e5\n#undef M\nM\n",
                      PP, &err),
               DYN_OK);
  EXPECT_TOK(&lx, "mass", 5);
  EXPECT_TOK(&lx, "7.5", 5);
  EXPECT_TOK(&lx, "knee_angle", 5);
  EXPECT_TOK(&lx, "KNEE", 5);
  EXPECT_TOK(&lx, "1e5", 5);
  EXPECT_TOK(&lx, "M", 7);
  dyn_lex_close(&lx);
  /* a self-referencing macro does not loop */
  CHECK_STATUS(open_s(&lx, "#define A A B\nA\n", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "A", 2);
  EXPECT_TOK(&lx, "B", 2);
  dyn_lex_close(&lx);
  /* continuation lines */
  CHECK_STATUS(open_s(&lx, "#define L 1 \\\n 2\nL\n", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "1", 3);
  EXPECT_TOK(&lx, "2", 3);
  dyn_lex_close(&lx);
  CHECK_STATUS(open_s(&lx, "\n#define F(x) x\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "function-like");
}

static void test_braces(void) {
  dyn_lexer lx;
  dyn_error err;
  /* SIMM dynamic.jnt style: {expr} after expansion, printed with %lf (6 decimals) */
  CHECK_STATUS(open_s(&lx,
                      "#define BM 75\n#define TM {0.3229 * BM}\nmass TM\n"
                      "x {1/3} { (1+2) * -2 } {{2}*{3}} {1e-3*2}\n",
                      PP, &err),
               DYN_OK);
  EXPECT_TOK(&lx, "mass", 3);
  EXPECT_TOK(&lx, "24.217500", 3);
  EXPECT_TOK(&lx, "x", 4);
  EXPECT_TOK(&lx, "0.333333", 4);
  EXPECT_TOK(&lx, "-6.000000", 4);
  EXPECT_TOK(&lx, "6.000000", 4);
  EXPECT_TOK(&lx, "0.002000", 4);
  CHECK(lx.pp.warnings[DYN_WARN_ROUNDED_BRACE] == 0); /* 1/3 changes by 1e-6 relative only */
  dyn_lex_close(&lx);
  /* the talus case of docs/formats.md#preprocessing: 3.49e-06 -> 0.000003 (-14 %), counted as a
   * warning */
  CHECK_STATUS(open_s(&lx, "inertia {3.49e-06 * 1}\n", PP, &err), DYN_OK);
  dyn_lex_next(&lx);
  EXPECT_TOK(&lx, "0.000003", 1);
  CHECK(lx.pp.warnings[DYN_WARN_ROUNDED_BRACE] == 1);
  dyn_lex_close(&lx);
  /* exact option */
  CHECK_STATUS(open_s(&lx, "inertia {3.49e-06 * 1}\n", PP | DYN_LEX_EXACT_BRACES, &err), DYN_OK);
  dyn_lex_next(&lx);
  double v = 0;
  const char *t = dyn_lex_next(&lx);
  CHECK(t && (v = atof(t)) == 3.49e-06);
  CHECK(lx.pp.warnings[DYN_WARN_ROUNDED_BRACE] == 0);
  dyn_lex_close(&lx);
  /* errors */
  CHECK_STATUS(open_s(&lx, "a\nb {1 +}\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "{1 +}");
  CHECK_STATUS(open_s(&lx, "{1/0}\n", PP, &err), DYN_ERR_PREPROC);
  CHECK_STR_CONTAINS(err.message, "not finite");
  CHECK_STATUS(open_s(&lx, "\n\n{2 * 3\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 3);
  CHECK_STR_CONTAINS(err.message, "expected '}'");
  CHECK_STATUS(open_s(&lx, "{2 * UNDEFINED}\n", PP, &err), DYN_ERR_PREPROC);
  CHECK_STR_CONTAINS(err.message, "expected a number");
}

static void test_conditionals(void) {
  dyn_lexer lx;
  dyn_error err;
  CHECK_STATUS(open_s(&lx,
                      "#define A 2\n"            /* 1 */
                      "#if A > 1 && defined(A)\n" /* 2 */
                      "x\n"                       /* 3 */
                      "#elif 1\n"                 /* 4 */
                      "y\n"                       /* 5 */
                      "#else\n"                   /* 6 */
                      "z\n"                       /* 7 */
                      "#endif\n"                  /* 8 */
                      "#ifdef B\n"                /* 9 */
                      "#if garbage ((\n"          /* 10: not evaluated, region inactive */
                      "no\n"                      /* 11 */
                      "#endif\n"                  /* 12 */
                      "#elif defined A && !defined B\n" /* 13 */
                      "yes\n"                     /* 14 */
                      "#endif\n"                  /* 15 */
                      "#ifndef B\n"               /* 16 */
                      "w\n"                       /* 17 */
                      "#endif\n"                  /* 18 */
                      "#if (3 * 4) % 5 == 2 ? 0 : 1\n" /* 19 */
                      "no2\n"                     /* 20 */
                      "#endif\n"                  /* 21 */
                      "#pragma anything here\n"   /* 22: other directive = comment */
                      "end\n",
                      PP, &err),
               DYN_OK);
  EXPECT_TOK(&lx, "x", 3);
  EXPECT_TOK(&lx, "yes", 14);
  EXPECT_TOK(&lx, "w", 17);
  EXPECT_TOK(&lx, "end", 23);
  CHECK(dyn_lex_next(&lx) == NULL);
  dyn_lex_close(&lx);
  CHECK_STATUS(open_s(&lx, "a\n#endif\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "#endif without #if");
  CHECK_STATUS(open_s(&lx, "\n#if 1\n#else\n#else\n#endif\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 4);
  CHECK_STATUS(open_s(&lx, "\n#ifdef X\n\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "expected #endif");
  CHECK_STATUS(open_s(&lx, "#if 1 / 0\n#endif\n", PP, &err), DYN_ERR_PREPROC);
  CHECK_STR_CONTAINS(err.message, "division by zero");
  CHECK_STATUS(open_s(&lx, "#if 1 +\n#endif\n", PP, &err), DYN_ERR_PREPROC);
  CHECK(err.line == 1);
}

static void test_include(void) {
  dyn_lexer lx;
  dyn_error err;
  /* #include "file" relative to the including file; tokens keep their original file/line */
  CHECK_STATUS(dyn_lex_open(&lx, "tests/io/good/pp/pp_main.txt", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "before", 3);
  CHECK_STR_CONTAINS(dyn_lex_file(&lx), "pp_main.txt");
  EXPECT_TOK(&lx, "inside", 3);
  CHECK_STR_CONTAINS(dyn_lex_file(&lx), "pp_inc.txt");
  EXPECT_TOK(&lx, "1.25", 3);
  EXPECT_TOK(&lx, "after", 5);
  CHECK_STR_CONTAINS(dyn_lex_file(&lx), "pp_main.txt");
  EXPECT_TOK(&lx, "2.500000", 5); /* macro defined in the included file, used after it */
  dyn_lex_close(&lx);
  /* an error inside an included file names that file and its line */
  CHECK_STATUS(dyn_lex_open(&lx, "tests/io/good/pp/pp_bad_outer.txt", PP, &err), DYN_ERR_PREPROC);
  CHECK_STR_CONTAINS(err.file, "pp_bad_inner.txt");
  CHECK(err.line == 3);
  /* recursion is bounded */
  CHECK_STATUS(dyn_lex_open(&lx, "tests/io/good/pp/pp_self.txt", PP, &err), DYN_ERR_PREPROC);
  CHECK_STR_CONTAINS(err.message, "nested deeper");
  CHECK(err.line == 2);
  /* a missing include: I/O error at the #include line */
  CHECK_STATUS(dyn_lex_open(&lx, "tests/io/good/pp/pp_missing.txt", PP, &err), DYN_ERR_IO);
  CHECK(err.line == 2);
  CHECK_STR_CONTAINS(err.message, "does_not_exist.txt");
  CHECK_STATUS(dyn_lex_open(&lx, "tests/io/good/pp/no_such_file.txt", PP, &err), DYN_ERR_IO);
}

static void test_lexer(void) {
  dyn_lexer lx;
  dyn_error err;
  /* CRLF, rest of line, peek, more_on_line */
  CHECK_STATUS(open_s(&lx, "name  My Model 2 \r\nmass 3.5\r\nbad abc\r\nx", PP, &err), DYN_OK);
  EXPECT_TOK(&lx, "name", 1);
  char *rest;
  CHECK_STATUS(dyn_lex_rest_of_line(&lx, &rest, &err), DYN_OK);
  CHECK(rest && !strcmp(rest, "My Model 2"));
  free(rest);
  int pl = 0;
  const char *pk = dyn_lex_peek(&lx, &pl);
  CHECK(pk && !strcmp(pk, "mass") && pl == 2);
  EXPECT_TOK(&lx, "mass", 2);
  CHECK(dyn_lex_more_on_line(&lx));
  double v;
  CHECK_STATUS(dyn_lex_read_double(&lx, "mass", &v, &err), DYN_OK);
  CHECK(v == 3.5);
  CHECK(!dyn_lex_more_on_line(&lx));
  EXPECT_TOK(&lx, "bad", 3);
  CHECK_STATUS(dyn_lex_read_double(&lx, "bad", &v, &err), DYN_ERR_VALUE);
  CHECK(err.line == 3);
  CHECK_STR_CONTAINS(err.message, "expected a number after 'bad', found 'abc'");
  EXPECT_TOK(&lx, "x", 4);
  CHECK_STATUS(dyn_lex_read_double(&lx, "x", &v, &err), DYN_ERR_PARSE);
  CHECK_STR_CONTAINS(err.message, "found end of file");
  CHECK(err.line == 4);
  dyn_lex_close(&lx);
  /* numbers: whole token, finite, locale independent */
  CHECK_STATUS(open_s(&lx, "1e-3 -2.5E+2 inf 0x10 1.5.2 7 7.5 yes Off maybe", PP, &err), DYN_OK);
  CHECK_STATUS(dyn_lex_read_double(&lx, "a", &v, &err), DYN_OK);
  CHECK(v == 1e-3);
  CHECK_STATUS(dyn_lex_read_double(&lx, "a", &v, &err), DYN_OK);
  CHECK(v == -250.0);
  CHECK_STATUS(dyn_lex_read_double(&lx, "a", &v, &err), DYN_ERR_VALUE);
  CHECK_STATUS(dyn_lex_read_double(&lx, "a", &v, &err), DYN_ERR_VALUE);
  CHECK_STATUS(dyn_lex_read_double(&lx, "a", &v, &err), DYN_ERR_VALUE);
  int iv;
  CHECK_STATUS(dyn_lex_read_int(&lx, "n", &iv, &err), DYN_OK);
  CHECK(iv == 7);
  CHECK_STATUS(dyn_lex_read_int(&lx, "n", &iv, &err), DYN_ERR_VALUE);
  CHECK_STATUS(dyn_lex_read_bool(&lx, "b", &iv, &err), DYN_OK);
  CHECK(iv == 1);
  CHECK_STATUS(dyn_lex_read_bool(&lx, "b", &iv, &err), DYN_OK);
  CHECK(iv == 0);
  CHECK_STATUS(dyn_lex_read_bool(&lx, "b", &iv, &err), DYN_ERR_VALUE);
  dyn_lex_close(&lx);
}

static void test_pairs(void) {
  dyn_lexer lx;
  dyn_error err;
  double x, y;
  /* spaces anywhere inside, split over tokens and lines, exponents and '+'
   * (docs/formats.md#xy-pairs) */
  CHECK_STATUS(open_s(&lx, "(0,1) ( - 1.5 , 2 ) (1e-3,+2)\n(3,\n 4) next\n(5 6)\n(1, abc)\n(7, 8",
                      PP, &err),
               DYN_OK);
  CHECK(dyn_lex_at_pair(&lx));
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_OK);
  CHECK(x == 0 && y == 1);
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_OK);
  CHECK(x == -1.5 && y == 2);
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_OK);
  CHECK(x == 1e-3 && y == 2);
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_OK);
  CHECK(x == 3 && y == 4);
  CHECK(dyn_lex_line(&lx) == 2);
  CHECK(!dyn_lex_at_pair(&lx));
  EXPECT_TOK(&lx, "next", 3);
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_ERR_PARSE); /* no comma */
  CHECK(err.line == 4);
  CHECK_STR_CONTAINS(err.message, "(5 6)");
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_ERR_VALUE);
  CHECK(err.line == 5);
  CHECK_STATUS(dyn_lex_read_pair(&lx, "f", &x, &y, &err), DYN_ERR_PARSE); /* unclosed */
  CHECK(err.line == 6);
  CHECK_STR_CONTAINS(err.message, "expected ')'");
  dyn_lex_close(&lx);
}

static void test_funcref(void) {
  dyn_lexer lx;
  dyn_error err;
  int id;
  char *gc;
  CHECK_STATUS(open_s(&lx, "f5(knee_angle) f6( knee angle ) f7 (hip) f12(time) next f5knee g1(x)",
                      PP, &err),
               DYN_OK);
  CHECK_STATUS(dyn_lex_read_funcref(&lx, NULL, "tx function", &id, &gc, &err), DYN_OK);
  CHECK(id == 5 && gc && !strcmp(gc, "knee_angle"));
  free(gc);
  /* blanks inside the parentheses are removed (names are single tokens, docs/formats.md#names) */
  CHECK_STATUS(dyn_lex_read_funcref(&lx, NULL, "tx function", &id, &gc, &err), DYN_OK);
  CHECK(id == 6 && gc && !strcmp(gc, "kneeangle"));
  free(gc);
  CHECK_STATUS(dyn_lex_read_funcref(&lx, NULL, "tx function", &id, &gc, &err), DYN_OK);
  CHECK(id == 7 && gc && !strcmp(gc, "hip"));
  free(gc);
  const char *t = dyn_lex_next(&lx);
  CHECK_STATUS(dyn_lex_read_funcref(&lx, t, "excitation", &id, &gc, &err), DYN_OK);
  CHECK(id == 12 && gc && !strcmp(gc, "time"));
  free(gc);
  EXPECT_TOK(&lx, "next", 1);
  CHECK_STATUS(dyn_lex_read_funcref(&lx, NULL, "r3 function", &id, &gc, &err), DYN_ERR_PARSE);
  CHECK_STR_CONTAINS(err.message, "expected 'f<N>(<gencoord>)' after 'r3 function', found 'f5knee'");
  CHECK_STATUS(dyn_lex_read_funcref(&lx, NULL, "r3 function", &id, &gc, &err), DYN_ERR_PARSE);
  CHECK(gc == NULL);
  dyn_lex_close(&lx);
  CHECK(dyn_parse_function_name("f0", &id) && id == 0);
  CHECK(!dyn_parse_function_name("f", &id));
  CHECK(!dyn_parse_function_name("f-1", &id));
  CHECK(!dyn_parse_function_name("f99999999999", &id));
}

static void test_function_body(void) {
  dyn_lexer lx;
  dyn_error err;
  dyn_function f;
  const char *end;
  dyn_function_kind kind;
  CHECK(dyn_function_begin_kind("beginlinearfunction", &kind, &end) && kind == DYN_FUNC_LINEAR &&
        !strcmp(end, "endlinearfunction"));
  CHECK(!dyn_function_begin_kind("beginsegment", &kind, &end));
  CHECK_STATUS(open_s(&lx, "beginfunction f3\n(0,0)\n(1, 2)\n(2,3)\nendfunction\n", PP, &err),
               DYN_OK);
  dyn_lex_next(&lx);
  dyn_lex_next(&lx);
  memset(&f, 0, sizeof f);
  f.kind = DYN_FUNC_LINEAR;
  CHECK_STATUS(dyn_lex_read_function_body(&lx, "endfunction", "function f3", 1, &f, &err), DYN_OK);
  CHECK(f.n == 3 && f.line == 1 && f.coef != NULL);
  CHECK_NEAR(dyn_function_eval(&f, 0.5, NULL, NULL), 1.0, 1e-15, 0); /* linear: exact */
  dyn_function_free(&f);
  dyn_lex_close(&lx);
  /* one point -> DYN_ERR_VALUE at the block line */
  CHECK_STATUS(open_s(&lx, "x\n(0,0)\nendfunction\n", PP, &err), DYN_OK);
  dyn_lex_next(&lx);
  memset(&f, 0, sizeof f);
  CHECK_STATUS(dyn_lex_read_function_body(&lx, "endfunction", "function f3", 1, &f, &err),
               DYN_ERR_VALUE);
  CHECK(err.line == 1 && f.x == NULL);
  CHECK_STR_CONTAINS(err.message, "at least 2");
  dyn_lex_close(&lx);
  /* x not increasing -> DYN_ERR_VALUE at the pair's line */
  CHECK_STATUS(open_s(&lx, "x\n(0,0)\n(2,1)\n(1,0)\nendfunction\n", PP, &err), DYN_OK);
  dyn_lex_next(&lx);
  memset(&f, 0, sizeof f);
  CHECK_STATUS(dyn_lex_read_function_body(&lx, "endfunction", "function f3", 1, &f, &err),
               DYN_ERR_VALUE);
  CHECK(err.line == 4);
  CHECK_STR_CONTAINS(err.message, "must increase");
  dyn_lex_close(&lx);
  /* missing end keyword */
  CHECK_STATUS(open_s(&lx, "x\n(0,0)\n(2,1)\nbeginfunction f4\n", PP, &err), DYN_OK);
  dyn_lex_next(&lx);
  memset(&f, 0, sizeof f);
  CHECK_STATUS(dyn_lex_read_function_body(&lx, "endfunction", "function f3", 1, &f, &err),
               DYN_ERR_PARSE);
  CHECK(err.line == 4);
  CHECK_STR_CONTAINS(err.message, "found 'beginfunction'");
  dyn_lex_close(&lx);
}

static void test_names(void) {
  CHECK(dyn_name_eq("r-knee", "r_knee"));
  CHECK(dyn_name_eq("knee.angle", "knee angle"));
  CHECK(!dyn_name_eq("knee", "Knee")); /* case-sensitive (docs/formats.md#names) */
  CHECK(!dyn_name_eq("a", "ab"));
  char buf[40];
  dyn_fmt_double(buf, sizeof buf, 0.1);
  CHECK(!strcmp(buf, "0.1"));
  dyn_fmt_double(buf, sizeof buf, 1.0 / 3.0);
  CHECK(dyn_strtod(buf, NULL) == 1.0 / 3.0); /* round trip is exact by construction */
}

int main(void) {
  test_comments();
  test_define();
  test_braces();
  test_conditionals();
  test_include();
  test_lexer();
  test_pairs();
  test_funcref();
  test_function_body();
  test_names();
  return check_summary();
}
