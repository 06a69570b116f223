/* io_internal.h -- internals shared by the readers and writers of src/io (never installed).
 *
 * Two layers, both allocation-checked, bounded, without global state:
 *
 * 1. The preprocessor (preproc.c, docs/formats.md#preprocessing): turns a file into one text buffer
 *    in which every line remembers its origin (file, 1-based line), so errors name the ORIGINAL
 *    file and line even through #include. It strips C comments, expands object-like #define macros,
 *    evaluates {expr} arithmetic (rounded like SIMM's acpp printf("%lf"), i.e. 6 decimals, unless
 *    DYN_LEX_EXACT_BRACES), handles #if/#ifdef/#ifndef/#elif/#else/#endif and #include "file".
 *    Any other line starting with '#' becomes an empty line (a comment).
 *
 * 2. The lexer (lexer.c, docs/formats.md#lexical-rules): whitespace-separated tokens over that
 *    buffer, with the original file/line of each token, `#`-tokens skipping the rest of their line,
 *    rest-of-line reads, numbers via dyn_strtod (locale independent), `(x, y)` pairs that tolerate
 *    spaces anywhere and may be split over tokens/lines, `f<N>(gc)` references, CRLF.
 *
 * Typical use (a reader):
 *
 *   dyn_lexer lx;
 *   if (dyn_lex_open(&lx, path, DYN_LEX_PREPROCESS, err) != DYN_OK) return err->code;
 *   const char *tok;
 *   while ((tok = dyn_lex_next(&lx)) != NULL) {
 *     if (!strcmp(tok, "mass")) {
 *       if (dyn_lex_read_double(&lx, "mass", &mass, err) != DYN_OK) goto fail;
 *     } else ...
 *   }
 *   dyn_lex_close(&lx);
 *
 * Errors: every dyn_lex_* reader that fails fills err with the original file and line of the
 * offending token (or of the last token read, at end of input) and a message of the form
 * "expected <what> after '<keyword>', found '<token>'" (or "found end of file").
 * Codes: DYN_ERR_VALUE when a token is present but is not a valid finite number, DYN_ERR_PARSE
 * for structure (missing token, missing ')' ...), DYN_ERR_PREPROC for preprocessor errors,
 * DYN_ERR_IO when the file cannot be read, DYN_ERR_LIMIT for the built-in limits below,
 * DYN_ERR_NOMEM.
 *
 * This API is shared by every reader in src/io (jnt, msl, mot, ktx, params); keep it stable.
 */
#ifndef DYN_IO_INTERNAL_H
#define DYN_IO_INTERNAL_H

#include <stddef.h>

#include "common/dyn_internal.h"
#include "dynsim_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- limits (each exceeded one is DYN_ERR_LIMIT, or DYN_ERR_PREPROC for the preprocessor) */
#define DYN_IO_MAX_FILE_BYTES (64L * 1024 * 1024)  /* one input file (models, params) */
#define DYN_IO_MAX_DATA_BYTES (1024L * 1024 * 1024) /* one .mot / .ktx data file */
#define DYN_IO_MAX_OUTPUT_ROWS 1000000             /* rows of a run (params end/step) */
#define DYN_IO_MAX_MAGNITUDE 1e12                  /* |v| of a function point or data value */
#define DYN_IO_MAX_INCLUDE_DEPTH 16                /* nested #include */
#define DYN_IO_MAX_MACRO_DEPTH 64                  /* nested macro expansion */
#define DYN_IO_MAX_EXPR_DEPTH 200                  /* parentheses in #if and {expr} */
#define DYN_IO_MAX_PAIR_CHARS 512                  /* characters inside one (x, y) pair */

/* ---- lexer open flags */
#define DYN_LEX_RAW 0                /* no preprocessing (params.txt) */
#define DYN_LEX_PREPROCESS 1         /* run the preprocessor of docs/formats.md#preprocessing */
#define DYN_LEX_EXACT_BRACES 2       /* with PREPROCESS: {expr} printed with %.17g, no rounding */
#define DYN_LEX_NO_HASH_COMMENTS 4   /* do not skip tokens starting with '#'
                                        (docs/formats.md#comments) */
#define DYN_LEX_DATA 8               /* a data file (.mot, .ktx): DYN_IO_MAX_DATA_BYTES limit */

/* ---- preprocessor output */
typedef struct dyn_pp_text {
  char *text;        /* NUL-terminated, lines end in '\n'; owned */
  size_t len;        /* strlen(text) */
  int nline;         /* number of lines in text */
  int *line_file;    /* (nline) index into files of each output line; owned */
  int *line_no;      /* (nline) 1-based line in that file; owned */
  char **files;      /* (nfile) paths as opened (the top file as given); owned */
  int nfile;
  int warnings[DYN_WARN_COUNT]; /* DYN_WARN_ROUNDED_BRACE counts {expr} changed > 1 % */
  dyn_read_warning *warning_list; /* (nwarning) each counted warning with file:line; owned */
  int nwarning;
} dyn_pp_text;

/* Preprocess `path` (flags: DYN_LEX_EXACT_BRACES). On failure *out is zeroed. */
dyn_status dyn_pp_run_file(const char *path, int flags, dyn_pp_text *out, dyn_error *err);
/* Same on an in-memory text named `name` (for tests and fuzzers; #include resolves relative
 * to the directory of `name`). `text` need not be NUL-terminated. */
dyn_status dyn_pp_run_string(const char *name, const char *text, size_t len, int flags,
                             dyn_pp_text *out, dyn_error *err);
/* Same without preprocessing: only CRLF and NUL handling and the line table. */
dyn_status dyn_pp_raw_string(const char *name, const char *text, size_t len, dyn_pp_text *out,
                             dyn_error *err);
void dyn_pp_free(dyn_pp_text *pp);
/* Move the preprocessor's warnings (counts and list) to a reader's file struct. */
void dyn_pp_take_warnings(dyn_pp_text *pp, int *counts, dyn_read_warning **list, int *n);

/* Read a whole file into a malloc'd NUL-terminated buffer (NUL bytes kept; callers decide). */
dyn_status dyn_io_read_file(const char *path, char **data, size_t *len, dyn_error *err);
/* Same with another size limit (DYN_IO_MAX_DATA_BYTES for data files). */
dyn_status dyn_io_read_file_max(const char *path, long max_bytes, char **data, size_t *len,
                                dyn_error *err);

/* ---- lexer */
typedef struct dyn_lexer {
  dyn_pp_text pp;      /* the text being tokenised; owned */
  size_t pos;          /* next character to read in pp.text */
  int oline;           /* 0-based output line of pos */
  int flags;
  char *tok;           /* current token, NUL-terminated; owned, valid until the next read */
  size_t tokcap;
  int tok_oline;       /* 0-based output line of the current token (-1 before the first) */
  const char *tok_file; /* original file of the current token (points into pp.files) */
  int tok_line;         /* original 1-based line of the current token (0 before the first) */
  char *peek;          /* buffer of dyn_lex_peek; owned */
  size_t peekcap;
} dyn_lexer;

/* CONSTRUCTOR. Open and (flags & DYN_LEX_PREPROCESS) preprocess `path`. On failure lx is
 * zeroed (dyn_lex_close on it is a no-op). */
dyn_status dyn_lex_open(dyn_lexer *lx, const char *path, int flags, dyn_error *err);
/* CONSTRUCTOR. Same over an in-memory text named `name`. */
dyn_status dyn_lex_open_string(dyn_lexer *lx, const char *name, const char *text, size_t len,
                               int flags, dyn_error *err);
/* DESTRUCTOR. Nullable, idempotent. */
void dyn_lex_close(dyn_lexer *lx);

/* The next token, or NULL at end of input. Tokens starting with '#' skip the rest of their
 * line (unless DYN_LEX_NO_HASH_COMMENTS). The pointer is valid until the next read.
 * Out of memory while copying a token also returns NULL (readers then report "found end of
 * file"; acceptable because tokens are at most one line long). */
const char *dyn_lex_next(dyn_lexer *lx);
/* The token dyn_lex_next would return, without consuming it; NULL at end. *line (Nullable)
 * gets its original line. The pointer is valid until the next read or peek. */
const char *dyn_lex_peek(dyn_lexer *lx, int *line);
/* The rest of the current token's line after it, trimmed of blanks (may be ""), consumed.
 * *out is malloc'd (caller frees). For `name <rest of line>`, `bone_path`, filenames. */
dyn_status dyn_lex_rest_of_line(dyn_lexer *lx, char **out, dyn_error *err);
/* Skip to the end of the current token's line. */
void dyn_lex_skip_line(dyn_lexer *lx);
/* 1 if the next token is on the same original line as the current one. */
int dyn_lex_more_on_line(dyn_lexer *lx);

/* Read the next token as a finite double (whole token must be a number). `after` names the
 * keyword for the message: "expected a number after 'mass', found 'abc'". */
dyn_status dyn_lex_read_double(dyn_lexer *lx, const char *after, double *v, dyn_error *err);
/* Same for an integer (decimal, optional sign, within int range). */
dyn_status dyn_lex_read_int(dyn_lexer *lx, const char *after, int *v, dyn_error *err);
/* Read the next token as a name (any token). "expected <what> after '<after>'" at EOF. */
dyn_status dyn_lex_read_name(dyn_lexer *lx, const char *what, const char *after,
                             const char **tok, dyn_error *err);
/* Read the next token as a boolean (docs/formats.md#booleans: yes/no true/false on/off, any
 * case). */
dyn_status dyn_lex_read_bool(dyn_lexer *lx, const char *after, int *v, dyn_error *err);
/* 1 if the next non-blank character starts a pair, i.e. is '('. */
int dyn_lex_at_pair(dyn_lexer *lx);
/* Read "(x, y)" starting at the next non-blank character; blanks may appear anywhere inside
 * and the pair may span tokens and lines up to ')'. Exponents and '+' accepted
 * (docs/formats.md#numbers superset). The pair becomes the current token for line purposes. */
dyn_status dyn_lex_read_pair(dyn_lexer *lx, const char *after, double *x, double *y,
                             dyn_error *err);
/* Read a function reference `f<N>(<gencoord>)` (spaces allowed inside the parentheses, which
 * may be split over tokens), as in joint DOFs, moving points and `excitation`. *gc is
 * malloc'd (caller frees). If `first` is non-NULL it is the already-read token that starts the
 * reference (e.g. a point coordinate token); otherwise the next token is read. */
dyn_status dyn_lex_read_funcref(dyn_lexer *lx, const char *first, const char *after, int *id,
                                char **gc, dyn_error *err);

/* Append a warning "file:line: text" to *list (grown; *n counts). Out of memory drops it. */
void dyn_io_warn(dyn_read_warning **list, int *n, const char *file, int line, const char *fmt, ...)
    DYN_PRINTF(5, 6);

/* Fill err with the original file and line of the current token. */
/* Skip a `begin<x>` block to its `end<x>` (nested blocks of the same name counted); the
 * begin token was just read. DYN_ERR_PARSE naming the begin line at end of file. */
dyn_status dyn_lex_skip_block(dyn_lexer *lx, const char *begin_tok, dyn_error *err);
/* A token for "found X" in messages: 'tok' (cut at 60 chars) or "end of file" for NULL. */
const char *dyn_lex_quote(const char *t, char *buf, size_t n);

dyn_status dyn_lex_error(const dyn_lexer *lx, dyn_error *err, dyn_status code, const char *fmt,
                         ...) DYN_PRINTF(4, 5);
/* File (original) of the current token, never NULL. */
const char *dyn_lex_file(const dyn_lexer *lx);
/* Original line of the current token. */
int dyn_lex_line(const dyn_lexer *lx);

/* ---- helpers shared by the .jnt and .msl readers */

/* Parse "f<N>" (N non-negative decimal, whole token). Returns 1 and sets *id on success. */
int dyn_parse_function_name(const char *tok, int *id);
/* Function kind of a begin keyword: beginfunction / beginnaturalcubicspline ->
 * NATURAL_CUBIC, beginlinearfunction -> LINEAR, beginstepfunction -> STEP, begingcvspline ->
 * GCV. Returns 1 on a match and sets *kind and *end_kw (the matching end keyword). */
int dyn_function_begin_kind(const char *tok, dyn_function_kind *kind, const char **end_kw);
/* Read the body of a function block: pairs until the token `end_kw`. Fills f->x, f->y, f->n,
 * f->line (= line of the begin keyword, given) and calls dyn_function_prepare. For GCV an
 * optional `cutoff <Hz>` or a bare number before the pairs sets cutoff_hz. Errors: fewer than
 * 2 points or x not strictly increasing -> DYN_ERR_VALUE naming the block line / the pair line;
 * missing end keyword -> DYN_ERR_PARSE. On failure f is freed. `what` names the block in
 * messages ("function f5", "tendon curve of muscle rect_fem"). */
/* A whole `begin<kind> f<N> ... end<kind>` block after its begin token (any of the five kinds,
 * docs/formats.md#function-blocks): reads the name and the body into *f (kind and id set; zeroed on
 * failure). */
dyn_status dyn_lex_read_function_block(dyn_lexer *lx, const char *begin_tok, dyn_function *f,
                                       dyn_error *err);
dyn_status dyn_lex_read_function_body(dyn_lexer *lx, const char *end_kw, const char *what,
                                      int begin_line, dyn_function *f, dyn_error *err);

/* Compare two names with docs/formats.md#names mapping (every non-[A-Za-z0-9] character counts as
 * '_'), case-sensitively. Returns 1 if equal. */
int dyn_name_eq(const char *a, const char *b);
/* Parse a boolean token (docs/formats.md#booleans). Returns 1 and sets *v on success, 0
 * otherwise. */
int dyn_parse_bool(const char *tok, int *v);

/* Grow *arr (element size `elem`) so that it holds at least `need` elements; *cap tracks the
 * capacity. New memory is zeroed. Returns 0 on success, -1 on overflow or out of memory (the
 * array is then unchanged). */
int dyn_grow(void **arr, int *cap, int need, size_t elem);

/* Format a double with %.17g-class round-trip precision (the bytes of strfromd's "%.15g" when
 * that reads back exactly, else of its "%.17g", in round-to-nearest) into buf (>= 32 bytes),
 * '.' as the decimal point whatever the locale; used by every writer (.jnt, .msl, .mot, .ktx).
 * fmt_double.cpp: shortest digits from Dragonbox, no printf machinery. */
#define DYN_FMT_DOUBLE_MAX 31 /* the longest text it writes ("-2.2250738585072009e-308": 24) */
size_t dyn_fmt_double(char *buf, size_t size, double v); /* returns strlen(buf) */
/* One double in the strfromd format fmt ("%[.prec]{e,f,g}", no length modifier), '.' as the
 * decimal point whatever the locale (the .mot header's %f; tests compare dyn_fmt_double with it). */
void dyn_fmt_number(char *buf, size_t size, const char *fmt, double v);
/* Same but never with an exponent (for numbers inside (x, y) pairs, docs/formats.md#numbers): the
 * fewest decimals (up to 340) that read back exactly; buf >= 720 bytes (DYN_FMT_FIXED_SIZE). */
#define DYN_FMT_FIXED_SIZE 720
void dyn_fmt_fixed(char *buf, size_t size, double v);
/* Give a writer's temporary output file (af->direct == 0, just opened) a stdio buffer of
 * min(want, 16 KiB) bytes: a write() per 16 KiB instead of one per 4 KiB. Not more: a buffer
 * the size of the file (it was up to 1 MiB) is fresh heap memory on every run, and faulting its
 * pages in cost more than the write() calls it saved (the inverse run's 75 KB of output: 0.20 ms
 * more inside the run, benchmarks/README.md "Session 7"). Returns the buffer, to be freed after
 * the file is committed or aborted (NULL: stdio's own buffer is kept; stdout and devices always
 * keep theirs). mot_write.c. */
char *dyn_io_file_buffer(dyn_atomic_file *af, size_t want);

#ifdef __cplusplus
}
#endif

#endif /* DYN_IO_INTERNAL_H */
