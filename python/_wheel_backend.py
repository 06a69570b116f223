"""A minimal PEP 517 / PEP 660 build backend for the pure-Python dynsim package.

It writes a py3-none-any wheel of dynsim/*.py (plus dynsim/_build_tree.py: the build/lib of
the checkout it was built from, a fallback for finding libdynsim) with the metadata of pyproject.toml ([project]
name, version, description, requires-python, dependencies), so that installing needs no
third-party build tool and no network. Editable installs put a .pth file on the path.
"""
import base64
import hashlib
import os
import re
import tarfile
import zipfile

HERE = os.path.dirname(os.path.realpath(__file__))


def _project():
    text = open(os.path.join(HERE, "pyproject.toml"), encoding="utf-8").read()
    sect = text.split("[project]", 1)[1].split("\n[", 1)[0]

    def val(key):
        m = re.search(r'^%s\s*=\s*"([^"]*)"' % key, sect, re.M)
        return m.group(1) if m else None
    m = re.search(r"^dependencies\s*=\s*\[([^\]]*)\]", sect, re.M)
    deps = re.findall(r'"([^"]+)"', m.group(1)) if m else []
    return {"name": val("name"), "version": val("version"), "summary": val("description"),
            "requires_python": val("requires-python"), "deps": deps}


def _metadata():
    p = _project()
    lines = ["Metadata-Version: 2.1", "Name: " + p["name"], "Version: " + p["version"]]
    if p["summary"]:
        lines.append("Summary: " + p["summary"])
    if p["requires_python"]:
        lines.append("Requires-Python: " + p["requires_python"])
    lines += ["Requires-Dist: " + d for d in p["deps"]]
    return p, "\n".join(lines) + "\n"


def _record_line(arc, data):
    h = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (arc, h, len(data))


def _write_wheel(wheel_directory, files):
    """files: list of (archive name, bytes). Returns the wheel's file name."""
    p, meta = _metadata()
    dist = "%s-%s" % (p["name"], p["version"])
    info = dist + ".dist-info"
    files = list(files) + [
        (info + "/METADATA", meta.encode()),
        (info + "/WHEEL", b"Wheel-Version: 1.0\nGenerator: dynsim _wheel_backend\n"
                          b"Root-Is-Purelib: true\nTag: py3-none-any\n"),
        (info + "/top_level.txt", b"dynsim\n")]
    record = [_record_line(a, d) for a, d in files] + [info + "/RECORD,,"]
    files.append((info + "/RECORD", ("\n".join(record) + "\n").encode()))
    name = dist + "-py3-none-any.whl"
    with zipfile.ZipFile(os.path.join(wheel_directory, name), "w", zipfile.ZIP_DEFLATED) as z:
        for arc, data in files:
            z.writestr(zipfile.ZipInfo(arc, date_time=(2026, 1, 1, 0, 0, 0)), data)
    return name


def _package_files():
    out = []
    pkg = os.path.join(HERE, "dynsim")
    for f in sorted(os.listdir(pkg)):
        if f.endswith(".py"):
            with open(os.path.join(pkg, f), "rb") as fh:
                out.append(("dynsim/" + f, fh.read()))
    return out


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_editable(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    # remember the build tree of this checkout (if built), so that the installed package finds
    # the library there when neither DYNSIM_LIB nor pkg-config name one (dynsim/_lib.py)
    libdir = os.path.join(os.path.dirname(HERE), "build", "lib")
    hint = "BUILD_LIBDIR = %r\n" % (libdir if os.path.isdir(libdir) else None)
    return _write_wheel(wheel_directory, _package_files() + [("dynsim/_build_tree.py",
                                                              hint.encode())])


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    return _write_wheel(wheel_directory, [("dynsim_editable.pth", (HERE + "\n").encode())])


def build_sdist(sdist_directory, config_settings=None):
    p = _project()
    base = "%s-%s" % (p["name"], p["version"])
    name = base + ".tar.gz"
    with tarfile.open(os.path.join(sdist_directory, name), "w:gz") as t:
        for f in ["pyproject.toml", "_wheel_backend.py", "README.md"]:
            if os.path.exists(os.path.join(HERE, f)):
                t.add(os.path.join(HERE, f), base + "/" + f)
        for arc, _ in _package_files():
            t.add(os.path.join(HERE, arc), base + "/" + arc)
        meta = _metadata()[1].encode()
        import io
        ti = tarfile.TarInfo(base + "/PKG-INFO")
        ti.size = len(meta)
        t.addfile(ti, io.BytesIO(meta))
    return name
