"""``redkin compile`` (cli/cache.py): every declared kernel is compiled for its signature (in worker processes
with --jobs > 1, then loaded from the cache they filled), every compiled path called once, and the wall and CPU
time of each printed; afterwards no kernel compiles again. A kernel that fails is one error line, status 2."""
import redkin.cli.cache as C
from redkin.cli import run


def _names(lines):
    return [ln.rsplit(None, 5)[0].strip() for ln in lines]


def test_compile_calls_every_kernel_and_prints_its_time(capsys):
    code = run(["compile", "--jobs", "1"])
    out, err = capsys.readouterr()
    lines = out.strip().splitlines()
    assert code == 0 and err == ""
    names = [name for name, _, _ in C.declared_kernels()] + [name for name, _ in C.warm_calls()]
    assert _names(lines[:-1]) == names
    assert len(names) > 20 and all(len(d.signatures) == 1 for _, d, _ in C.declared_kernels())
    assert all(ln.endswith(" s CPU") for ln in lines) and lines[-1].startswith("all (cached for later runs)")
    assert run(["compile", "--quiet"]) == 0 and capsys.readouterr().out == ""


def test_a_kernel_failing_in_a_worker_is_one_line_and_status_2(capsys, monkeypatch):
    class Uncompiled:                                  # two kernels not compiled here: the workers' path
        def __init__(self):
            self.overloads = {}

    monkeypatch.setattr(C, "declared_kernels", lambda: [("ik.a", Uncompiled(), ()), ("ik.b", Uncompiled(), ())])
    monkeypatch.setattr(C, "load_cached", lambda dispatcher, sig: False)
    monkeypatch.setattr(C, "build_order", lambda todo: ["ik.no_such_kernel"])   # what the (fresh) worker fails on
    assert run(["compile", "--jobs", "2"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == "redkin: error: compiling ik.no_such_kernel: no such kernel\n"


def test_a_kernel_in_the_cache_is_loaded_without_a_worker(capsys, monkeypatch):
    def no_workers(*args):
        raise AssertionError("a worker started for a cached kernel")

    assert run(["compile", "--jobs", "1", "--quiet"]) == 0    # (every kernel in this process and in the cache)
    monkeypatch.setattr(C, "compile_in_workers", no_workers)
    assert run(["compile", "--jobs", "2"]) == 0
    assert capsys.readouterr().out.startswith(f"({len(C.declared_kernels())} loaded from the cache)")


def test_compiled_code_follows_the_callees_through_globals_and_module_attributes():
    from redkin._backend import ik, nlink
    code = C.compiled_code(nlink._serial.py_func)              # nlink_chunks calls K.both_bases (ik's, via K.)
    assert {nlink.peel_rows.py_func.__code__, ik.both_bases.py_func.__code__,
            ik.ik_kernel.py_func.__code__} <= code
    assert ik.chunk_blocks.py_func.__code__ not in code      # (a callee of ik_both_bases, not of nlink_chunks)


def test_the_workers_take_the_longest_kernel_first_and_every_kernel_once():
    kernels = C.declared_kernels()
    order = C.build_order(kernels)
    assert sorted(order) == sorted(name for name, _, _ in kernels)
    size = {name: sum(len(c.co_code) for c in C.compiled_code(d.py_func)) for name, d, _ in kernels}
    assert size[order[0]] == max(size.values()) and order[0] == "nearest.nearest_kernel"


def test_without_numba_there_is_nothing_to_compile(capsys, monkeypatch):
    monkeypatch.setattr(C, "COMPILED", False)
    assert run(["compile"]) == 0
    assert "nothing to compile" in capsys.readouterr().out
