"""The policies by name, built in one place: :data:`POLICIES` and :func:`policy_from`.

Examples
--------
>>> policy_from("limits", eps_rate=0.5)
LimitMargin(eps_rate=0.5, grid_step=0.008726646259971648, smooth=0.2, prefer=None, limit_margin=0.017453292519943295)
>>> list(POLICIES)
['constant', 'mid-range', 'manipulability', 'limits', 'random-per-sample', 'clearance', 'repulsive']
"""
from __future__ import annotations

from typing import Any

from . import objectives
from .avoidance import Clearance, Repulsive
from .policies import Constant, LimitMargin, Manipulability, Maximize, MidRange, Policy, RandomPerSample

__all__ = ["POLICIES", "policy_from"]

#: The policies by name, in the order the CLI and the docs list them. A user's policy class may be added
#: (``POLICIES["preferred"] = Preferred``) to make it available by name.
POLICIES = {cls.name: cls for cls in (Constant, MidRange, Manipulability, LimitMargin, RandomPerSample, Clearance,
                                      Repulsive)}


def policy_from(policy: Policy | str, **options: Any) -> Policy:
    """A :class:`Policy` from itself, or from its name in :data:`POLICIES` and its options.

    Parameters
    ----------
    policy : Policy, str, Objective or callable
        A policy, a name of :data:`POLICIES`, or what to maximise: an
        :class:`redkin.planning.objectives.Objective` or a function
        ``f(arm, q) -> (...)`` (larger is better), which gives :class:`Maximize`.
    **options
        The policy's parameters (only with a name or an objective), e.g. ``eps_rate=0.5``.

    Raises
    ------
    ValueError
        Unknown name; an option the policy does not take (the message lists
        those it takes); options given with a Policy object; a bad value.
    TypeError
        ``policy`` is neither a Policy, a str, an Objective nor a function.

    Examples
    --------
    >>> policy_from("mid-range", start=0.3)
    MidRange(start=0.3, eps_rate=1.0, prefer=None)
    """
    if isinstance(policy, Policy):
        if options:
            raise ValueError(f"options {', '.join(sorted(options))} go with a policy name; a Policy object "
                             f"holds its own: {type(policy).__name__}(...)")
        return policy
    if isinstance(policy, objectives.Objective) or (callable(policy) and not isinstance(policy, (type, str))):
        bad = sorted(set(options) - set(Maximize.options()) | ({"objective"} & set(options)))
        if bad:
            raise ValueError(f"a function to maximise takes the options {', '.join(Maximize.options()[:-1])}; "
                             f"got {', '.join(bad)}")
        return Maximize(objective=policy, **options)
    if not isinstance(policy, str):
        raise TypeError(f"policy must be a Policy, one of {', '.join(POLICIES)}, an Objective or a function "
                        f"f(arm, q) -> (...); got {policy!r}")
    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {', '.join(POLICIES)}; got {policy!r}")
    cls = POLICIES[policy]
    bad = sorted(set(options) - set(cls.options()))
    if "prefer" in bad:
        raise ValueError(f"policy {policy!r} does not take prefer: a preferred eps weighs against an objective "
                         f"(manipulability, limits, a function) or a middle (mid-range); "
                         + ("give eps= to hold one eps" if policy == "constant" else "random draws ignore it"))
    if bad:
        raise ValueError(f"policy {policy!r} takes the options {', '.join(cls.options())}; got {', '.join(bad)}")
    return cls(**options)
