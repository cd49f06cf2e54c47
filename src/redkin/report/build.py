"""The analysis report (``redkin report --out DIR``, run by ``make run``): one HTML page.

The page is a list of sections. A section is a function
``section(arm, out, progress) -> (title, html)``: it may write figures into the
folder ``out`` (and link them by file name), must report its steps with
``progress(text)``, and returns its title (plain text, escaped here) and an
HTML fragment. Sections are listed in :data:`SECTIONS`, in page order; their
sizes (samples, grid) are keyword arguments with the report's defaults.
:mod:`redkin.report.html` holds the helpers they share.
"""
from __future__ import annotations

import html
import time
from pathlib import Path

from jinja2 import Template
from tqdm import tqdm

from .._io import package_version
from .kinematics import kinematics_section
from .other_arms import other_arms_section
from .redundancy import redundancy_section
from .study import study_section
from .trajectory import trajectory_section
from .dynamics import dynamics_section
from .obstacles import obstacles_section

__all__ = ["build_report", "SECTIONS", "UNITS"]



#: The page's one statement of units and labels (its intro); sections and captions do not repeat it.
UNITS = ("Units: every figure is drawn in the paper's units, lengths in cm and angles in degrees (time in s), "
         "so it compares with the paper's figures; this includes the trajectory figures and the animation. "
         "Every table gives the unit of each column in its header (m, deg, rad/s, ...; manipulability, eq. (45), "
         "in m³ in tables and figures alike). IK branches are written (base, elbow), e.g. (+1, -1): base +1 "
         "has q1 = atan2(y, x) (the end point in front of the base), elbow -1 has q3 ≤ 0 (elbow up).")

#: The report's sections, in page order.
SECTIONS = [kinematics_section, redundancy_section, trajectory_section, obstacles_section, dynamics_section,
            other_arms_section, study_section]

_PAGE = Template("""<!doctype html>
<html><head><meta charset="utf-8"><title>redkin report: {{ arm_name }}</title>
<style>
body { font-family: sans-serif; max-width: 1200px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; } caption { caption-side: top; text-align: left; font-style: italic; padding: 0.3em 0; }
figure { margin: 1em 0; } img { max-width: 100%; } figcaption { font-size: 0.9em; color: #555; }
</style></head><body>
<h1>redkin analysis report</h1>
<p>{{ arm_repr }}<br>redkin {{ version }}; generated in {{ seconds }} s.</p>
<p id="units">{{ units }}</p>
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
            done.append(dict(title=html.escape(title), html=body))
            bar.update(1)
    page = _PAGE.render(arm_name=html.escape(arm.name), arm_repr=html.escape(repr(arm)), version=package_version(),
                        units=html.escape(UNITS),
                        seconds=f"{time.perf_counter() - t0:.1f}", sections=done)
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
