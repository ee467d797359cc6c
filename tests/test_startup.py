"""What a command imports: only what it needs (issue 15), checked in fresh processes.

A module a command does not use costs start-up time on every call; these tests name the
packages that must stay out of ``signworld path`` and ``signworld plan``, and check that the
one import hidden from numba (PyYAML) comes back when numba has a configuration file to read.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grid.mapio import write_map

ROOT = Path(__file__).resolve().parent.parent

# never needed by a command that neither draws, prompts, asks scipy nor reads numba's YAML file
UNUSED = ("scipy", "matplotlib", "prompt_toolkit", "yaml", "dask", "distributed", "unified_planning")

# runs the command line in this process, then prints the modules it imported (a module that is
# to load on first use, importlib.util.LazyLoader's or signlang's for interegular, counts once it has)
_PROBE = """
import json, sys
UNLOADED = ("_LazyModule", "_RunOnFirstUse")
from engine.cli.program import main
code = main(sys.argv[1:])
loaded = sorted(name for name, module in sys.modules.items() if type(module).__name__ not in UNLOADED)
print(json.dumps({"code": code, "modules": loaded}))
"""


def imported_modules(arguments: list[str], cwd: Path) -> set[str]:
    """The modules imported by one run of ``signworld ARGUMENTS`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *arguments], cwd=cwd, capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.splitlines()[-1])
    assert result["code"] == 0
    return set(result["modules"])


def packages(modules: set[str]) -> set[str]:
    return {name.split(".")[0] for name in modules}


@pytest.fixture()
def small_map(tmp_path: Path) -> Path:
    blocked = np.zeros((30, 40), dtype=bool)
    blocked[5:25, 20] = True
    path = tmp_path / "wall.map"
    write_map(path, blocked)
    return path


def test_path_on_a_map_imports_only_what_it_uses(small_map: Path) -> None:
    arguments = ["path", str(small_map), "--start", "2,15", "--goal", "37,15", "--json"]
    # once to fill the kernel cache: a run that compiles imports what compiling needs (numba's
    # extension look-up among them), and the cache may be cold or stale (another checkout)
    imported_modules(arguments, small_map.parent)
    modules = imported_modules(arguments, small_map.parent)
    assert "numba" in packages(modules)  # the planners did run
    assert not packages(modules) & {*UNUSED, "lark", "signlang", "networkx", "rich", "xml"}
    assert "kb.model" not in modules  # the path vocabulary alone, not the sign model
    assert "importlib.metadata" not in modules  # numba's look-up of extensions, see grid._jit.njit
    assert "grid.blocking" not in modules  # a path that is found needs no blocking analysis
    assert "numpy.ma" not in modules  # numba types arrays without asking numpy.ma (grid._jit)


def test_plan_imports_no_drawing_prompting_scipy_or_networkx(tmp_path: Path) -> None:
    world = ROOT / "examples" / "relocation.sign"
    used = packages(imported_modules(["plan", str(world), "--json"], tmp_path))
    assert {"numba", "lark"} <= used
    assert not used & {*UNUSED, "networkx"}  # the common plan is a graph of the engine's own


def test_a_piped_plan_report_imports_neither_rich_nor_interegular(tmp_path: Path) -> None:
    # the report is written as rich would write it to a pipe (engine.ui.report), the grammar is
    # loaded from the cache (lark checks terminals with interegular only when it analyses one)
    world = ROOT / "examples" / "relocation.sign"
    imported_modules(["plan", str(world)], tmp_path)  # the grammar cache filled, should it be empty
    modules = imported_modules(["plan", str(world)], tmp_path)
    assert not packages(modules) & {"rich", "interegular"}


def test_lark_still_checks_a_strict_grammar_with_interegular() -> None:
    # interegular loads on first use (signlang), and lark still finds terminals that collide
    probe = """
import signlang, sys, lark
print(type(sys.modules["interegular"]).__name__)
try:
    lark.Lark("start: A | B\\nA: /ab?/\\nB: /a[bc]/\\n", parser="lalr", lexer="basic", strict=True)
except lark.exceptions.LexError as error:
    print(str(error).splitlines()[0], type(sys.modules["interegular"]).__name__)
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.splitlines() == ["_RunOnFirstUse", "Collision between Terminals A and B.  module"]


def test_arrays_are_typed_as_numba_types_them() -> None:
    # grid._jit types arrays without numpy.ma while it is not loaded: the same numba types
    from numba.core.typing.typeof import typeof_impl

    import grid._jit  # noqa: F401

    typeof_array = typeof_impl.dispatch(np.ndarray)
    readonly = np.zeros((2, 3), np.bool_)
    readonly.setflags(write=False)
    arrays = [
        np.zeros(3),
        np.zeros((3, 4), np.int32)[:, ::2],
        np.zeros((2, 2), order="F"),
        readonly,
        np.zeros(0, np.complex64),
        np.zeros(2, "U3"),
        np.zeros((1, 1, 1), np.uint8),
    ]
    for array in arrays:
        assert typeof_array(array, None) == typeof_array.numbas(array, None)
    from numba.core.errors import NumbaValueError

    for typing in (typeof_array, typeof_array.numbas):
        with pytest.raises(NumbaValueError, match="Unsupported array dtype"):
            typing(np.zeros(2, "V3"), None)


def test_numbas_runtime_is_compiled_once_and_then_loaded(tmp_path: Path) -> None:
    # the first process compiles numba's runtime and keeps it beside the kernels; the next ones
    # load it; a damaged file is compiled again and replaced
    probe = """
import numpy as np
from grid._jit import njit
@njit()
def ramp(n: int) -> np.ndarray:
    return np.arange(n) * 2  # allocates: the runtime is needed
print(ramp(4).tolist())
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(tmp_path))

    def run() -> str:
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
        return done.stdout.strip()

    assert run() == "[0, 2, 4, 6]"
    (kept,) = (tmp_path / "signworld-runtime").iterdir()
    written = kept.stat().st_mtime_ns
    assert run() == "[0, 2, 4, 6]"
    assert kept.stat().st_mtime_ns == written  # loaded, not written again
    kept.write_bytes(b"damaged")
    assert run() == "[0, 2, 4, 6]"
    assert kept.read_bytes() != b"damaged"


def test_compiling_a_kernel_still_initialises_numbas_extensions() -> None:
    # the grid kernels skip numba's look-up of extension entry points when they load from the
    # cache; numba makes it before it compiles anything (grid._jit.njit)
    probe = """
import numpy as np
import numba.core.entrypoints as entrypoints
from grid._jit import njit
from grid.label import label_cells
label_cells(np.zeros((2, 2), bool))
@njit()
def successor(x: int) -> int:
    return x + 1
print(successor(1), entrypoints._already_initialized)
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.split() == ["2", "True"]


def test_numba_still_reads_its_configuration_file(tmp_path: Path) -> None:
    # PyYAML is hidden from numba's import only when there is no file for it to read
    (tmp_path / ".numba_config.yaml").write_text("developer_mode: 1\n")
    probe = "import grid._jit, numba.core.config as c; print(c.DEVELOPER_MODE)"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("NUMBA_DEVELOPER_MODE", None)
    done = subprocess.run(
        [sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True, env=env, check=True
    )
    assert done.stdout.strip() == "1"


def test_sign_graph_queries_leave_networkx_unimported() -> None:
    # the engine asks SignGraph's queries on every plan; only the encoding (.graph) is networkx
    probe = """
import sys
from kb.graph import SignGraph
from kb.model import KnowledgeBase, Sign
graph = SignGraph.of_kb(KnowledgeBase("A1", (Sign("place"), Sign("X1", isa=("place",))), ()))
print(graph.instances_of("place"), "networkx" in sys.modules)
print(len(graph.graph), "networkx" in sys.modules)
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.splitlines() == ["('X1',) False", "2 True"]


@pytest.mark.parametrize(("given", "seen"), [(None, "1"), ("3", "3")])
def test_the_program_runs_blas_in_one_thread_unless_told(given: str | None, seen: str) -> None:
    # numpy's OpenBLAS would start a thread per core at import, for nothing the commands compute
    probe = (
        "import os, sys\n"
        "from engine.cli import program\n"
        "program._single_threaded_blas()\n"
        "import numpy\n"
        "print(os.environ.get(program.BLAS_THREADS_VARIABLE))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    env["PYTHONPATH"] = str(ROOT)
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.strip() == seen


def test_a_cached_kernel_loads_without_the_numba_modules_it_inlines(tmp_path: Path) -> None:
    # np.zeros is numba.np.arrayobj's: a loaded kernel runs without that module's code having
    # run, which runs before anything is compiled; the cache files stay numba's own format
    (tmp_path / "kern.py").write_text(
        "import numpy as np\n"
        "import grid._jit\n"
        "import numba\n"
        "@numba.njit(cache=True)\n"
        "def zeros_then(n):\n"
        "    a = np.zeros(n)\n"
        "    a[0] = max(n, 3)\n"
        "    return a\n"
    )
    probe = """
import sys, kern, numba, numpy as np
from llvmlite.binding import ffi
timing = list(ffi.lib._lock._cblist)  # numba's timing of LLVM calls, off while a kernel loads
state = lambda: type(sys.modules.get("numba.np.arrayobj")).__name__
print(kern.zeros_then(3).tolist(), sum(kern.zeros_then.stats.cache_hits.values()), state())
@numba.njit
def later(n):
    return np.empty(n).shape[0] + np.ones(2).sum()
value = later(4)
timed = later.overloads[(numba.int64,)].metadata["timers"]["llvm_lock"]  # a compilation is timed
print(value, state(), list(ffi.lib._lock._cblist) == timing, timed > 0)
"""
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{tmp_path}", NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def run() -> list[str]:
        done = subprocess.run(
            [sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True, env=env, check=True
        )
        return done.stdout.splitlines()

    assert run() == ["[3.0, 0.0, 0.0] 0 module", "6.0 module True True"]  # compiled and written
    assert run() == ["[3.0, 0.0, 0.0] 1 _RunOnFirstUse", "6.0 module True True"]  # loaded, then compiled


def test_a_cached_kernels_bitcode_is_parsed_only_to_link_it(tmp_path: Path) -> None:
    # the names a cached library defines are kept beside the kernels by the first load (which
    # parses the bitcode); later loads read them, and the bitcode is parsed when a compilation
    # links the kernel in; a damaged file is parsed again and replaced
    (tmp_path / "kern.py").write_text(
        "import numpy as np\n"
        "import grid._jit\n"
        "import numba\n"
        "@numba.njit(cache=True)\n"
        "def cube(x):\n"
        "    return np.full(2, x * x * x)\n"
    )
    probe = """
import kern, numba, numpy as np
first = kern.cube(3).tolist()
library = kern.cube.overloads[kern.cube.signatures[0]].library
parsed = library._shared_module is not None
@numba.njit
def later(x):
    return kern.cube(x)[1] + 1  # links cube's library in
print(first, parsed, later(2), library._shared_module is not None)
"""
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{tmp_path}", NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def run() -> str:
        done = subprocess.run(
            [sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True, env=env, check=True
        )
        return done.stdout.strip()

    assert run() == "[27, 27] True 9 True"  # compiled: numba's own library
    assert not (tmp_path / "cache" / "signworld-symbols").exists()
    assert run() == "[27, 27] True 9 True"  # loaded: the bitcode parsed, its names kept
    # one file per library: the kernel's and numba's runtime's (grid._jit loads it from the cache)
    (kept,) = [p for p in (tmp_path / "cache" / "signworld-symbols").iterdir() if "cube" in p.read_text()]
    names = json.loads(kept.read_text())
    assert run() == "[27, 27] False 9 True"  # loaded without parsing, parsed to link
    kept.write_text("damaged")
    assert run() == "[27, 27] True 9 True"
    assert json.loads(kept.read_text()) == names
