"""Event descriptions on /grid/events (grid_bus.events.text) read back to the values written, exactly."""
import pytest

from grid_bus.events import text as event_text

AWKWARD = [0.0, 0.01, 1e-05, 1 / 3, 12.5, 2.5e20, 30.0]


@pytest.mark.parametrize("a", AWKWARD)
@pytest.mark.parametrize("b", AWKWARD)
def test_every_description_reads_back_to_its_values(a, b):
    assert event_text.parse("apply_fault", "17", event_text.fault("17", a, b)) == {"r_pu": a, "x_pu": b}
    assert event_text.parse("set_wind", "wt03", event_text.set_wind("wt03", a, b)) == {"wind_mps": a, "ramp_s": b}
    assert event_text.parse("brake_pulse", "wt_3", event_text.brake_pulse("wt_3", a, b)) == \
        {"torque_pu": a, "duration_s": b}


def test_a_description_of_another_target_or_form_names_the_form_expected():
    with pytest.raises(ValueError, match=r"'wind of wt04 to 12.0 m/s over 0.0 s' is not of the form "
                                         r"'wind of D to W m/s over R s'"):
        event_text.parse("set_wind", "wt03", event_text.set_wind("wt04", 12.0, 0.0))
    with pytest.raises(ValueError, match=r"is not of the form 'three-phase fault at bus B \(bolted \| through"):
        event_text.parse("apply_fault", "16", event_text.fault("17", 0.0, 0.0))
    with pytest.raises(ValueError, match=r"a number in 'brake pulse 1.2.3 pu on wt01 for 0.1 s' is not one"):
        event_text.parse("brake_pulse", "wt01", "brake pulse 1.2.3 pu on wt01 for 0.1 s")
    with pytest.raises(ValueError, match="trip_branch events carry no values"):
        event_text.parse("trip_branch", "L1", "branch L1 opened")
