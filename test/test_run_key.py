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
