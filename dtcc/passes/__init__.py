"""IR → IR rewrites that never change a policy's decision and never raise its complexity M.

Each pass is a pure function of a tree and returns a new tree with leaf ids renumbered in
pre-order. ``algebra`` tidies conditions, ``deadcode`` removes branches proven unreachable,
``merge`` collapses splits whose sides decide identically (run it last: the others expose
merges). ``visits`` is the thesis' empirical pass: it removes branches no test episode
reached, so unlike the others its result is only guaranteed on the visited region.
"""

from dtcc.passes.algebra import algebra
from dtcc.passes.deadcode import deadcode
from dtcc.passes.merge import merge
from dtcc.passes.visits import visits

__all__ = ["algebra", "deadcode", "merge", "visits"]
