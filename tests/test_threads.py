"""The command line asks for one BLAS thread (infra.threads): before numpy is imported, a user's own choice kept."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from bipedcli.infra.threads import VARIABLES

PROBE = ("import json, os, sys; import bipedcli.cli.app; "
         "print(json.dumps({'numpy_loaded': 'numpy' in sys.modules, "
         "'env': {k: os.environ.get(k) for k in %r}}))" % (VARIABLES,))


def probe(**env):
    clean = {k: v for k, v in os.environ.items() if k not in VARIABLES}
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env={**clean, **env},
                         timeout=120, check=True)
    return json.loads(out.stdout)


def test_the_command_line_sets_one_blas_thread_before_numpy_is_loaded():
    got = probe()
    assert got["env"] == {k: "1" for k in VARIABLES}
    assert not got["numpy_loaded"]  # so the setting takes effect for the numpy imported after it


def test_a_thread_count_the_user_set_is_kept():
    got = probe(OPENBLAS_NUM_THREADS="3")
    assert got["env"]["OPENBLAS_NUM_THREADS"] == "3" and got["env"]["OMP_NUM_THREADS"] == "1"
