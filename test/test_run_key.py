"""grid_bus.run_key: who may be named as the requester of a service request."""

import pytest

from grid_bus.run_key import requester_refusal


@pytest.mark.parametrize("requester, refused", [
    ("grid_bus", "is reserved"), (" scenario ", "is reserved"),
    ("grid_bus\u200b", "contains '\\u200b' (U+200B)"),          # a zero-width space after it
    ("gr\u0456d_bus", "contains 'і' (U+0456)"),                # a Cyrillic i
    ("scen\u00adario", "contains '\\xad' (U+00AD)"),            # a soft hyphen
    ("relay 7: fault", ""), ("my_node (test-3)", ""),
])
def test_reserved_requesters_and_their_look_alikes_are_refused(requester, refused):
    """A service request names who asked; the run's own names are reserved, and every character
    outside printable ASCII is refused so that no look-alike of them gets into the event log."""
    why = requester_refusal(requester)
    assert (refused in why) if refused else why == "", why


def test_a_device_host_announcement_is_taken_only_with_the_run_s_tag():
    """A stranger's /device_hosts claim of the run's device (published before the run, it blocked
    the start-up) is ignored, logged once and counted in the summary; the host's own is taken."""
    import types
    from grid_bus import run_key
    from grid_bus.host_registry import HostRegistry
    warnings = []
    node = types.SimpleNamespace(create_subscription=lambda *a: None,
                                 get_logger=lambda: types.SimpleNamespace(warning=warnings.append))
    key = bytes(range(32))
    registry = HostRegistry(node, ["wt01"], {}, 1.0, key, None)

    def group(host, tag_key):
        g = types.SimpleNamespace(host=host, devices=["wt01"], buses=["1"], models=["two_inertia"], n_turbines=[1],
                                  rated_mva=[1.68], machine="m", pid=7, run_tag=[])
        g.run_tag = list(run_key.group_tag(tag_key, g))
        return g
    registry._on_group(group("intruder", None))
    registry._on_group(group("intruder", bytes(32)))
    assert registry.covered() == set() and registry.forged_groups.total == 2 and len(warnings) == 1
    assert registry.forged() == "2 host announcements not from this run dropped"
    registry._on_group(group("park", key))
    assert registry.covered() == {"wt01"}
