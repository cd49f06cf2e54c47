"""``redkin compile`` (cli/cache.py): every declared kernel is compiled for its signature, every compiled path
called once, and the time of each printed; afterwards no kernel compiles again."""
import redkin.cli.cache as C
from redkin.cli import run


def test_compile_calls_every_kernel_and_prints_its_time(capsys):
    code = run(["compile"])
    out, err = capsys.readouterr()
    lines = out.strip().splitlines()
    assert code == 0 and err == ""
    names = [name for name, _, _ in C.declared_kernels()] + [name for name, _ in C.warm_calls()]
    assert [ln.rsplit(None, 2)[0].strip() for ln in lines[:-1]] == names
    assert len(names) > 20 and all(len(d.signatures) == 1 for _, d, _ in C.declared_kernels())
    assert all(ln.endswith(" s") for ln in lines) and lines[-1].startswith("all (cached for later runs)")
    assert run(["compile", "--quiet"]) == 0 and capsys.readouterr().out == ""


def test_without_numba_there_is_nothing_to_compile(capsys, monkeypatch):
    monkeypatch.setattr(C, "COMPILED", False)
    assert run(["compile"]) == 0
    assert "nothing to compile" in capsys.readouterr().out
