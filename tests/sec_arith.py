"""tests/sec_arith.py - the reference arithmetic written in the code (tests/arith.py)."""
import os
import types

import arith
from harness import ARITH, RAY, REFS, ROOT, result, scene_args, skip


def test_arith():
    """The extended operations of gcc's x87 build are the ext_t ones, and the
    pictures are those of gcc's x87 build (RAY_X87_BUILD, build/387)."""
    t = types.SimpleNamespace(result=result, skip=skip, scene_args=scene_args, refs=REFS, ray_path=RAY)
    arith.run_sites(t)
    if ARITH != 'x87':
        skip('arith pictures: this build computes in double')
        return
    arith.run_pictures(t, os.path.join(ROOT, os.environ.get('RAY_X87_BUILD', 'build/387')),
                       int(os.environ.get('ARITH_EVERY', '1')))
