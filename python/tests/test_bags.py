"""read_log with the bag options (topic, mag_topic, temp_topic, time) against the CLI's
`inspect`, on the fixtures bags.MakeFixtures writes (skipped, saying why, without them)."""

import os
import pathlib

import numpy as np
import pytest

import plumb

FIXTURES = pathlib.Path(os.environ.get("PLUMB_BAG_FIXTURES", ""))
SIM = FIXTURES / "sim.mcap"
if not SIM.exists():
    # Under CI=true nothing a test needs may be missing: a failure, naming what to run.
    why = f"no {SIM}: run the ctest fixture bags.MakeFixtures (npm ci first)"
    if os.environ.get("CI") == "true":
        raise RuntimeError("CI=true, not skipped: " + why)
    pytestmark = pytest.mark.skip(reason=why)


def test_bag_topics_are_read_as_the_cli_reads_them(cli):
    log = plumb.read_log(SIM, topic="/imu/data", mag_topic="/imu/mag",
                         temp_topic="/imu/temperature")
    assert log.mag is not None and log.temp is not None
    # The fixture's temperature topic reads 25 + 0.1 t degC; the decoy topic reads 50.
    assert abs(np.median(log.temp) - 50) > 10
    decoy = plumb.read_log(SIM, topic="/imu/data", temp_topic="/cpu/temperature")
    np.testing.assert_allclose(decoy.temp, 50.0)
    r = cli("inspect", SIM, "--topic", "/imu/data", "--mag-topic", "/imu/mag", "--temp-topic",
            "/imu/temperature", check=False)  # the fixture has no still interval: exit 3
    for d in log.decisions:
        assert d in r.stdout, d
    assert any("/imu/temperature" in d for d in log.decisions)


def test_bag_time_and_rate_keywords():
    header = plumb.read_log(SIM, topic="/imu/data", temp_topic="/imu/temperature")
    receive = plumb.read_log(SIM, topic="/imu/data", temp_topic="/imu/temperature",
                             time="receive")
    assert len(header) == len(receive)
    with pytest.raises(plumb.InputError, match="time"):
        plumb.read_log(SIM, topic="/imu/data", time="wallclock")
    with pytest.raises(plumb.InputError):
        plumb.read_log(SIM, topic="/no/such/topic")
