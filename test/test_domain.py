"""wind_emulator.domain: one run per ROS domain on a host, the lock dropped when its holder ends."""
import subprocess
import sys

import pytest

from wind_emulator import domain


@pytest.fixture(autouse=True)
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(domain, "LOCK_DIR", tmp_path / "locks")


def test_a_second_claim_gets_the_next_free_domain_and_a_released_one_is_free_again():
    a = domain.claim("run a")
    b = domain.claim("run b")
    assert (a.domain_id, b.domain_id) == (0, 1)
    a.release()
    c = domain.claim("run c")
    assert c.domain_id == 0
    b.release(), c.release()


def test_a_held_domain_is_refused_with_its_holder():
    a = domain.claim("wind-emulator run park7", 7)
    with pytest.raises(domain.DomainInUse, match=r"ROS domain 7 is in use .*\d+ wind-emulator run park7"):
        domain.claim("another", 7)
    a.release()


def test_the_lock_goes_with_the_process_that_held_it(tmp_path):
    """A holder killed with SIGKILL leaves no taken domain (the kernel drops its flock)."""
    code = (f"import pathlib, os, signal; from wind_emulator import domain; "
            f"domain.LOCK_DIR = pathlib.Path({str(domain.LOCK_DIR)!r}); domain.claim('killed', 3); "
            f"print('held', flush=True); os.kill(os.getpid(), signal.SIGKILL)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert res.stdout.strip() == "held" and res.returncode == -9
    domain.claim("after", 3).release()


@pytest.mark.parametrize("value, message", [("abc", "ROS_DOMAIN_ID='abc' is not an integer in [0, 232]"),
                                            ("233", "ROS_DOMAIN_ID=233 is outside [0, 232]")])
def test_a_bad_ros_domain_id_is_named(value, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        domain.requested_domain(None, {"ROS_DOMAIN_ID": value})


def test_the_option_wins_over_the_environment_and_unset_means_choose():
    assert domain.requested_domain(5, {"ROS_DOMAIN_ID": "9"}) == 5
    assert domain.requested_domain(None, {"ROS_DOMAIN_ID": "9"}) == 9
    assert domain.requested_domain(None, {}) is None
    with pytest.raises(ValueError, match=r"ROS domain -1 is outside \[0, 232\]"):
        domain.requested_domain(-1, {})
