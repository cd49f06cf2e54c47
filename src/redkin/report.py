"""The analysis report (``redkin report --out DIR``, run by ``make run``): one HTML page.

The page is a list of sections. A section is a function
``section(arm, out, progress) -> (title, html)``: it may write figures into the
folder ``out`` (and link them by file name), must report its steps with
``progress(text)``, and returns its title and an HTML fragment. Sections are
listed in :data:`SECTIONS`, in page order; :func:`html_table` and
:func:`figure_html` are the helpers they share.
"""
from __future__ import annotations

import html
import math
import time
from pathlib import Path

import numpy as np
from jinja2 import Template
from tqdm import tqdm

from . import __version__, forward, inverse
from .model import powercube
from .plot import arm_figure_3d, save_figure

__all__ = ["build_report", "SECTIONS", "html_table", "figure_html", "kinematics_section", "roundtrip_stats"]


def html_table(header, rows, caption=None) -> str:
    """An HTML table of already formatted cells (escaped here)."""
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def figure_html(fig, out: Path, name: str, caption: str = "") -> str:
    """Save a Matplotlib figure as ``out/name`` and return an HTML ``<figure>`` for it."""
    save_figure(fig, Path(out) / name)
    cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption or name)}">{cap}</figure>'


# -- section: the kinematic model ---------------------------------------------------------------

def roundtrip_stats(arm, n=100_000, seed=0):
    """FK -> IK round trip over ``n`` random configurations inside ``arm``'s limits.

    For each q: ``p = position(q)``, ``eps = q2 + q3 + q4``, ``sols = ik_all(p, eps)``.
    Returns a dict: ``recovered`` (fraction of q found, up to 2 pi, in a valid
    branch), ``valid_per_target`` (mean number of valid branches), ``pos_max``
    and ``pos_median`` (|position(sol) - p| over all valid branches, m),
    ``eps_max`` (|eps(sol) - eps| mod 2 pi, rad), ``seconds`` (the IK call).
    """
    rng = np.random.default_rng(seed)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    q = rng.uniform(lo, hi, (n, 4))
    p = forward.position(arm, q)
    eps = q[:, 1:].sum(axis=1)
    inverse.ik_all(arm, p[:10], eps[:10])              # warm up both kernels (serial, parallel)
    inverse.ik_all(arm, p[:2 * inverse._SMALL], eps[:2 * inverse._SMALL])
    t0 = time.perf_counter()
    sols = inverse.ik_all(arm, p, eps)
    seconds = time.perf_counter() - t0
    qs = np.where(sols.ok[..., None], sols.q, 0.0)
    err = np.linalg.norm(forward.position(arm, qs) - p[:, None, :], axis=-1)[sols.ok]
    d_eps = np.abs(inverse.wrap(qs[..., 1:].sum(-1) - eps[:, None]))[sols.ok]
    same = np.all(np.abs(inverse.wrap(sols.q - q[:, None, :])) < 1e-9, axis=-1) & sols.ok
    return dict(n=n, recovered=float(same.any(axis=1).mean()), valid_per_target=float(sols.ok.sum(1).mean()),
                pos_max=float(err.max()), pos_median=float(np.median(err)), eps_max=float(d_eps.max()),
                seconds=seconds)


def _jacobian_check(arm, n=1000, seed=1):
    """Max |J - central finite differences| of the analytic Jacobian over n random q."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-math.pi, math.pi, (n, 4))
    h = 1e-6
    fd = np.stack([(forward.position(arm, q + h * e) - forward.position(arm, q - h * e)) / (2 * h)
                   for e in np.eye(4)], axis=-1)
    return float(np.abs(forward.jacobian(arm, q) - fd).max())


def kinematics_section(arm, out, progress):
    """D-H table (Table 1), FK/IK round-trip accuracy over 100 000 configurations, the arm in 3-D."""
    progress("kinematics: D-H table")
    dh_rows = [(i + 1, f"{a:g}", f"{math.degrees(al):g}", f"{d:g}", "fixed (0)" if j is None else f"q{j + 1}")
               for i, (a, al, d, j) in enumerate(arm.dh_table())]
    parts = [html_table(["i", "a_{i-1} (m)", "alpha_{i-1} (deg)", "d_i (m)", "joint"], dh_rows,
                        "Modified D-H parameters (paper Table 1); FK by eq. (11) equals the product of eqs. (6)-(10)")]
    rows = []
    lwa = arm.with_limits(powercube("lwa").limits, name="lwa limits")
    for label, a in (("preset limits", arm), ("LWA limits (±1.97 rad pitch)", lwa)):
        progress(f"kinematics: round trip, {label}")
        s = roundtrip_stats(a)
        rows.append([label, f"{s['n']:,}", f"{100 * s['recovered']:.3f} %", f"{s['valid_per_target']:.3f}",
                     f"{s['pos_max']:.2e}", f"{s['pos_median']:.2e}", f"{s['eps_max']:.2e}",
                     f"{4 * s['n'] / s['seconds'] / 1e6:.1f}"])
    parts.append(html_table(
        ["q sampled within", "configurations", "q recovered", "valid branches / target", "max |p err| (m)",
         "median |p err| (m)", "max |eps err| (rad)", "IK rate (M solutions/s)"], rows,
        "FK -> IK round trip: p = position(q), eps = q2+q3+q4, ik_all(p, eps); errors over every valid branch"))
    progress("kinematics: Jacobian check")
    parts.append(f"<p>Analytic Jacobian vs central finite differences (h = 1e-6) over 1000 random q: "
                 f"max |difference| = {_jacobian_check(arm):.2e}. The paper's eq. (16) is wrong "
                 f"(docs/errata.md).</p>")
    progress("kinematics: 3-D picture")
    q = np.array([0.6, 0.9, -1.2, -0.4])
    parts.append(figure_html(arm_figure_3d(arm, q), out, "arm_3d.png",
                             "The arm at q = (34.4, 51.6, -68.8, -22.9) deg; O base, A shoulder, B elbow, "
                             "C wrist, D end point (paper Fig. 3); dotted: reach circle at shoulder height"))
    return "Kinematic model (paper §2)", "\n".join(parts)


def redundancy_section(arm, out, progress):
    """Redundant space: Figs. 5, 11-13, joint-range tables, exact eps sets, redundancy maps (redkin.plot_redundancy)."""
    from .plot_redundancy import report_section
    return report_section(arm, out, progress)


def trajectory_section(arm, out, progress):
    """Trajectory tracking: Figs. 7-10, policy comparison, smoothness tables, LWA gaps, animation (redkin.report_trajectory)."""
    from .report_trajectory import trajectory_section as section
    return section(arm, out, progress)


#: The report's sections, in page order.
SECTIONS = [kinematics_section, redundancy_section, trajectory_section]

_PAGE = Template("""<!doctype html>
<html><head><meta charset="utf-8"><title>redkin report: {{ arm_name }}</title>
<style>
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; } caption { caption-side: top; text-align: left; font-style: italic; padding: 0.3em 0; }
figure { margin: 1em 0; } img { max-width: 100%; } figcaption { font-size: 0.9em; color: #555; }
</style></head><body>
<h1>redkin analysis report</h1>
<p>{{ arm_repr }}<br>redkin {{ version }}; generated in {{ seconds }} s.</p>
<ul>{% for s in sections %}<li><a href="#s{{ loop.index }}">{{ s.title }}</a></li>{% endfor %}</ul>
{% for s in sections %}<section id="s{{ loop.index }}"><h2>{{ s.title }}</h2>
{{ s.html }}
</section>{% endfor %}
</body></html>
""")


def build_report(arm, out, sections=None, quiet=False) -> Path:
    """Run every section and write ``out/report.html``; returns its path.

    Progress goes to stderr (a tqdm bar over the sections, with the current step).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sections = SECTIONS if sections is None else sections
    t0 = time.perf_counter()
    done = []
    with tqdm(total=len(sections), desc="report", unit="section", disable=quiet) as bar:
        def progress(text):
            bar.set_postfix_str(text, refresh=True)
        for fn in sections:
            title, body = fn(arm, out, progress)
            done.append(dict(title=title, html=body))
            bar.update(1)
    page = _PAGE.render(arm_name=html.escape(arm.name), arm_repr=html.escape(repr(arm)), version=__version__,
                        seconds=f"{time.perf_counter() - t0:.1f}", sections=done)
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
