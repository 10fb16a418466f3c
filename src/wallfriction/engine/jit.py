"""The one place for numba options (a test fails on a literal ``fastmath=`` elsewhere).

``fastmath`` keeps NaN and inf semantics (no ``nnan``/``ninf``), so that NaN detection works.
Caching is on unless ``WALLFRICTION_NUMBA_CACHE=0``, in ``NUMBA_CACHE_DIR`` or, when that
is not set, in ``$XDG_CACHE_HOME/wallfriction/numba`` (``~/.cache/...``); point
``NUMBA_CACHE_DIR`` at a project-local folder when several processes may compile at once.

numba's cache checks a kernel's own source file, not the kernels it calls: after an edit of a
callee, a cached caller can run stale machine code (it crashed with a segmentation fault here).
So the kernels are cached in a subfolder named after a hash of the
package's sources and the host CPU's name (:func:`cache_key`): any edit of the package starts
a fresh cache, and nodes of different CPU types never share one.

No ``contract`` (a * b + c fused into one FMA): with it, LLVM's choice of which product of
``a * b - c * d`` to fuse follows the control flow around the expression, so the same source
rounded differently (1) when a kind's code moved into a module of its own (the contact-kind
table, docs/notes/2026-12-17-kinds-table.md at commit 2276497) and (2) between a process that
compiled the kernels and one that loaded them from the cache: a run resumed from its checkpoint in a new
process then left the uninterrupted one (tests/test_workflow.py's SIGTERM tests). Without it
the arithmetic is the source's, operation by operation, in every process, and a refactor that
keeps the arithmetic keeps the bits (benchmarks/fingerprint.py). The cost was not measurable:
benchmarks/paper_cost.py at N = 10000, 40.3 CPU s per d without against 39.5-42.2 with.

A second trap (numba issue 8578, open): a cached serial kernel that calls a parallel one (the
solve loop calling nlgs.sweep_slabs or momentum.extrapolate) does not start numba's thread pool
when it is loaded from the cache, if it was compiled in a process that had loaded the parallel
kernel from the cache itself; its first prange then segfaults. It bit the accuracy study: a
job ran the default momentum solver (caching sweep_slabs), the plain-NLGS job compiled
nlgs.solve_slabs around the cached sweep_slabs, and the next process that loaded solve_slabs
crashed at its first step. :func:`start_thread_pool` does what the missing reload hook would
have done; every Simulation calls it.
"""

import hashlib
import os
import sys
from pathlib import Path

try:
    import fcntl
except ImportError:  # not POSIX: no lock, compile_once only checks its flag
    fcntl = None

import numba
from numba import njit

FASTMATH_FLAGS = {"nsz", "arcp", "afn"}
CACHE = os.environ.get("WALLFRICTION_NUMBA_CACHE", "1") != "0"


def source_digest() -> str:
    """Hash of every Python source of the wallfriction package."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha1()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def cache_key() -> str:
    """Subfolder of the cache: the package's sources and the CPU the code is compiled for.
    numba compiles for the host CPU, so a cache folder shared by cluster nodes of different CPU
    types would otherwise hold one type's machine code under another's compile-once flag."""
    from llvmlite import binding

    cpu = "".join(c if c.isalnum() or c in "-_" else "_" for c in binding.get_host_cpu_name())
    return f"src-{source_digest()}-{cpu}"


def default_cache_dir() -> str:
    """Where the kernels are cached when no NUMBA_CACHE_DIR is set: the user's cache folder
    (not numba's default, the package's __pycache__, which has no source guard)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "wallfriction", "numba")


if CACHE and not numba.config.CACHE_DIR:
    numba.config.CACHE_DIR = default_cache_dir()
if numba.config.CACHE_DIR and not os.path.basename(str(numba.config.CACHE_DIR)).startswith("src-"):
    numba.config.CACHE_DIR = os.path.join(numba.config.CACHE_DIR, cache_key())


def kernel(fn):
    """Compile ``fn`` as a serial numba kernel with the project's options."""
    return njit(fastmath=FASTMATH_FLAGS, cache=CACHE, nogil=True, error_model="numpy")(fn)


def parallel_kernel(fn):
    """Compile ``fn`` with ``prange`` loops on numba's thread pool (NUMBA_NUM_THREADS)."""
    return njit(fastmath=FASTMATH_FLAGS, cache=CACHE, nogil=True, error_model="numpy",
                parallel=True)(fn)


def start_thread_pool() -> int:
    """Start numba's thread pool (what numba's reload hook for cached parallel code does) and
    return its thread count. Idempotent and cheap after the first call."""
    return numba.get_num_threads()


COMPILED_FLAG = "compiled"


def compile_once(warm_up) -> bool:
    """Run ``warm_up`` (which compiles every kernel) once per cache folder: the first process
    runs it under an exclusive lock and leaves a flag; processes that come meanwhile wait on the
    lock, then find the flag. Parallel jobs then never compile the same kernel at the same time
    (numba issue 10128: processes that do can pair one kernel's cached index with another
    process's machine code). With caching off nothing is shared, and nothing is done (kernels
    compile as they are first called); with numba's default cache locations (no folder set)
    it runs ``warm_up`` without a lock or flag. Returns True when this process compiled."""
    if not CACHE:
        return False
    folder = str(numba.config.CACHE_DIR or "")
    if not folder:
        warm_up()
        return True
    path = Path(folder)
    flag = path / COMPILED_FLAG
    if flag.exists():
        return False
    path.mkdir(parents=True, exist_ok=True)
    with open(path / ".lock", "w") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if flag.exists():
            return False
        # a first run is otherwise silent for minutes
        print(f"compiling the kernels into {folder} (once per edit of the package and CPU type, "
              "about 2-3 min)", file=sys.stderr, flush=True)
        warm_up()
        flag.write_text(f"kernels compiled by process {os.getpid()}\n")
        return True
