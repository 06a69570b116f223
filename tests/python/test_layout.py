"""The ctypes structs of dynsim/_lib.py have the C compiler's layout: sizeof of each public
struct and offsetof of each field, from c_reference layout (compiled from c_api/*.h). A field
added, removed or retyped in a header fails here before it corrupts memory."""
import json
import subprocess

import dynsim._lib as L


def test_struct_layout_matches_c(c_reference):
    c = json.loads(subprocess.run([c_reference, "layout"], capture_output=True, text=True,
                                  check=True).stdout)
    L.lib()  # the optimizer structs' layout is chosen when the library is loaded
    assert set(c) == set(L.STRUCTS), "structs mirrored in Python != structs listed in C"
    for name, st in L.STRUCTS.items():
        py_fields = {f: getattr(st, f).offset for f, *_ in st._fields_}
        # every field c_reference lists, at the C offset; fields only Python lists (newer
        # optimizer fields) are covered by sizeof
        assert {f: py_fields.get(f) for f in c[name]["fields"]} == c[name]["fields"], name
        assert L.C.sizeof(st) == c[name]["sizeof"], name
        if name not in ("dyn_optimize_def", "dyn_optimize_result"):
            assert set(py_fields) == set(c[name]["fields"]), name
