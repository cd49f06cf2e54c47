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
    monkeypatch.setattr(C, "build_order", lambda todo: [["ik.no_such_kernel"]])   # what the (fresh) worker fails on
    assert run(["compile", "--jobs", "2"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == "redkin: error: compiling ik.no_such_kernel: no such kernel\n"


def test_the_workers_get_one_group_per_module_the_ik_kernels_first_the_parallel_builds_last():
    kernels = C.declared_kernels()
    groups = C.build_order(kernels)
    parallel = [name for name, d, _ in kernels if d.targetoptions.get("parallel")]
    assert sorted(n for g in groups for n in g) == sorted(name for name, _, _ in kernels) and parallel
    assert sorted(n for g in groups[-len(parallel):] for n in g) == sorted(parallel) and groups[0][0] == "ik.ik_one"
    assert all(len({name.split(".")[0] for name in g}) == 1 for g in groups)


def test_without_numba_there_is_nothing_to_compile(capsys, monkeypatch):
    monkeypatch.setattr(C, "COMPILED", False)
    assert run(["compile"]) == 0
    assert "nothing to compile" in capsys.readouterr().out
