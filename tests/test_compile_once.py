"""jit.compile_once: after an edit of the package, one job compiles and the others wait."""

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent("""
    import os, sys, time
    from wallfriction.engine import jit
    log = sys.argv[1]

    def warm_up():
        with open(log, "a") as f:
            f.write(f"start {os.getpid()}\\n")
        time.sleep(1.0)  # long enough for the other processes to reach the lock
        with open(log, "a") as f:
            f.write(f"end {os.getpid()}\\n")

    print("compiled" if jit.compile_once(warm_up) else "read")
""")


def test_one_process_compiles_the_others_wait(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), WALLFRICTION_NUMBA_CACHE="1")
    log = tmp_path / "warm_up.log"
    procs = [subprocess.Popen([sys.executable, "-c", SCRIPT, str(log)], env=env, stdout=subprocess.PIPE,
                              text=True) for _ in range(3)]
    said = sorted(p.communicate(timeout=120)[0].strip() for p in procs)
    assert all(p.returncode == 0 for p in procs)
    assert said == ["compiled", "read", "read"]
    lines = log.read_text().split()
    assert lines[0::2] == ["start", "end"], "the warm-up ran once, start to end"
    # a later process finds the flag in the per-source cache folder and does not compile
    again = subprocess.run([sys.executable, "-c", SCRIPT, str(log)], env=env, capture_output=True, text=True)
    assert again.stdout.strip() == "read"


def test_cache_folder_is_keyed_by_sources_and_cpu(tmp_path):
    """Nodes of different CPU types sharing one cache folder get different subfolders (numba
    compiles for the host CPU), and so different compile-once flags."""
    code = ("import numba; from llvmlite import binding; from wallfriction.engine import jit; "
            "print(numba.config.CACHE_DIR); print(binding.get_host_cpu_name()); print(jit.source_digest())")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    folder, cpu, digest = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                         text=True, check=True).stdout.split()
    assert os.path.dirname(folder) == str(tmp_path)
    assert os.path.basename(folder) == f"src-{digest}-{cpu}"
