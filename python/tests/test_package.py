# SPDX-License-Identifier: Apache-2.0
"""The installed package: its files, its version, its type stubs (they name exactly what the
module defines) and its docstrings (the header's doxygen comments)."""
import ast
import importlib.metadata
import os
import pydoc
import re
import sys

import opencv_dt
from conftest import REPO

PACKAGE_DIR = os.path.dirname(opencv_dt.__file__)
HEADER = os.path.join(REPO, "include", "opencv_dt", "stereo_dt_matcher.hpp")
sys.path.insert(0, os.path.join(REPO, "python", "tools"))
import header_docs  # noqa: E402  (the build's docstring extractor)


def test_the_installed_files_are_the_package_only():
    files = [str(f) for f in importlib.metadata.files("opencv_dt")]
    outside = [f for f in files if not re.match(r"opencv_dt(/|-[0-9.]+\.dist-info/)", f)]
    assert outside == []  # no C++ headers, CMake package or static library in the wheel
    names = {os.path.basename(f) for f in files if f.startswith("opencv_dt/")}
    assert {"__init__.py", "_opencv_dt.pyi", "py.typed"} <= names
    assert any(re.match(r"_opencv_dt\..*\.so$", n) for n in names)
    assert "site-packages" in PACKAGE_DIR  # the installed package, not python/opencv_dt


def test_the_version_is_the_cmake_projects():
    with open(os.path.join(REPO, "CMakeLists.txt"), encoding="utf-8") as f:
        version = re.search(r"project\(opencv_dt VERSION ([0-9.]+)", f.read()).group(1)
    assert opencv_dt.__version__ == version == importlib.metadata.version("opencv_dt")


def public(names):
    return {n for n in names if not n.startswith("_")} - {"annotations"}


def stub_names():
    with open(os.path.join(PACKAGE_DIR, "_opencv_dt.pyi"), encoding="utf-8") as f:
        tree = ast.parse(f.read())
    module, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            module.add(node.name)
            members[node.name] = {n.target.id if isinstance(n, ast.AnnAssign) else n.name
                                  for n in node.body if isinstance(n, (ast.AnnAssign, ast.FunctionDef))}
        elif isinstance(node, ast.FunctionDef):
            module.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            module.add(node.target.id)
    return public(module), members


def test_the_stubs_name_what_the_module_defines():
    module, members = stub_names()
    from opencv_dt import _opencv_dt
    assert module == public(dir(_opencv_dt))
    assert public(members["StereoDTMatcher"]) == public(dir(opencv_dt.StereoDTMatcher))
    assert set(opencv_dt.__all__) == module


def test_every_method_has_a_docstring():
    cls = opencv_dt.StereoDTMatcher
    for name in public(dir(cls)):
        member = getattr(cls, name)
        if callable(member):
            doc = member.__doc__ or ""
            # pybind11 starts with the signature; the text after it is ours.
            text = "\n".join(line for line in doc.split("\n") if not line.startswith(name + "("))
            assert len(text.strip()) > 20, name


def test_the_docstrings_are_the_headers_comments():
    with open(HEADER, encoding="utf-8") as f:
        documented = header_docs.documented_names(f.read())
    cls = opencv_dt.StereoDTMatcher
    for name, doc in documented:
        where = cls if name in ("StereoDTMatcher", "ExecutionMode") or name.startswith("EXEC_") \
            else getattr(cls, name)
        assert doc in where.__doc__, name
    assert "Weight of the SAD term" in cls.getAlpha.__doc__


def test_the_extractor_turns_doxygen_into_text():
    header = """
    /** @brief Does it.
    More about it.
    @code
        int x = f(1);
    @endcode
    @param a the first
       argument
    @return what it gives */
    CV_WRAP virtual int doIt(int a) const = 0;
    /** Shared by a getter and its setter. */
    CV_WRAP virtual int getB() const = 0; // e.g. notAMethod(
    CV_WRAP virtual void setB(int b) = 0;
    enum Mode { MODE_A = 0,  //!< the first mode
    """
    assert header_docs.documented_names(header) == [
        ("doIt", "Does it.\nMore about it.\n    int x = f(1);\n\nParameters:\n    a: the first argument"
                 "\n\nReturns: what it gives"),
        ("getB", "Shared by a getter and its setter."),
        ("setB", "Shared by a getter and its setter."),
        ("MODE_A", "the first mode"),
    ]


def test_help_reads_well():
    text = pydoc.render_doc(opencv_dt.StereoDTMatcher, renderer=pydoc.plaintext)
    for expected in ("drop-in for cv2.StereoSGBM", "compute(self", "dtype=numpy.float32",
                     "Parameters inherited from cv::StereoMatcher", "EXEC_REFERENCE: always the C++",
                     "setWeights(self", "weightsFileBytes", "load(path"):
        assert expected in text, expected
    assert issubclass(opencv_dt.error, RuntimeError) and "cv2.error" in opencv_dt.error.__doc__
