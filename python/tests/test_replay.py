"""plumb.replay: a finished log as plumb view replays it, against the CLI's page (the same
library call) and inspect's still intervals on the bundled example."""

import json
import os
import re
import subprocess
import urllib.request

import pytest

import plumb
from conftest import EXAMPLE


def test_replay_has_inspects_poses_and_each_state_is_the_pages(cli):
    r = plumb.replay(EXAMPLE)
    out = cli("inspect", EXAMPLE).stdout
    found = int(re.search(r"still intervals at [^:]*: (\d+)", out).group(1))
    assert r.poses == found
    assert len(r) == len(r.times)
    assert r.times[0] == 0.0 and r.times[-1] == pytest.approx(r.end_s)
    end = r.state(r.end_s)
    assert end["done"] is True
    assert end["coverage"]["poses"] == found
    assert end["rotation"]["motions"] == found - 1
    assert len(end["rotation"]["motion_list"]) == found - 1
    # Half way: the poses whose hold had ended, fewer than at the end, and not done.
    half = r.state(r.end_s / 2)
    assert half["done"] is False
    assert 0 < half["coverage"]["poses"] < found
    assert half["replay"]["t_s"] <= r.end_s / 2
    # The page of plumb view shows the same states.
    proc = subprocess.Popen([os.environ["PLUMB_CLI"], "view", "-q", EXAMPLE],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://\S+", line).group(0)
        t = half["replay"]["t_s"]
        direct = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # loopback only
        with direct.open(f"{url}state?t={t}", timeout=10) as f:
            page = json.loads(f.read())
        assert page["coverage"] == half["coverage"]
        assert page["hold"] == half["hold"]
        assert page["rotation"] == half["rotation"]
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def test_replay_refuses_a_step_that_is_not_positive():
    with pytest.raises(plumb.InputError, match="step must be positive"):
        plumb.replay(EXAMPLE, step_s=0)
