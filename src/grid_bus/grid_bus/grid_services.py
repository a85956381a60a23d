"""The grid node's fault and switching services (docs/architecture.md section 4, docs/live.md): /grid/apply_fault,
/grid/clear_fault, /grid/trip_branch, /grid/close_branch, /grid/switch_bank. A request is checked and queued by the
run's EventQueue and acts at the next step boundary or the requested later time; a refused one
(an unknown bus, a time in the past, a reserved requester name) is answered with why, and the
run goes on whatever the request was.
"""
from grid_bus import qos, run_key
from grid_bus.events.queue import Refused
from wind_emulator_interfaces.srv import ApplyFault, ClearFault, SwitchBank, SwitchBranch


class GridServices:
    """The services of `node`, a grid node with `queue` (EventQueue), `k` (the step being
    exchanged: requests act from k + 1 on) and `h` [s]."""

    def __init__(self, node):
        self.node = node
        services = ((ApplyFault, "grid/apply_fault", self._apply_fault),
                    (ClearFault, "grid/clear_fault", self._clear_fault),
                    (SwitchBranch, "grid/trip_branch", lambda q, r: self._switch(q, r, "trip_branch")),
                    (SwitchBranch, "grid/close_branch", lambda q, r: self._switch(q, r, "close_branch")),
                    (SwitchBank, "grid/switch_bank", self._switch_bank))
        for kind, name, handler in services:
            node.create_service(kind, name, handler, qos_profile=qos.SERVICES)

    def _answer(self, resp, kind, requester, request):
        """Refuse a reserved requester (run_key.RESERVED_REQUESTERS), else queue the request
        (`request(requester)`: an EventQueue call) and answer it."""
        why = run_key.requester_refusal(requester)
        if why:
            resp.success, resp.message = False, f"{kind}: {why}"
            return resp
        try:
            k, message = request(requester or "unknown")
        except Refused as why:
            resp.success, resp.message = False, f"{kind}: {why}"
            return resp
        resp.success, resp.message, resp.applied_at_s = True, message, k * self.node.h
        return resp

    def _apply_fault(self, req, resp):
        n = self.node
        return self._answer(resp, "apply_fault", req.requester, lambda who: n.queue.apply_fault(
            req.bus, req.r_pu, req.x_pu, req.duration_s, req.at_time_s, n.k, who))

    def _clear_fault(self, req, resp):
        n = self.node
        return self._answer(resp, "clear_fault", req.requester,
                            lambda who: n.queue.clear_fault(req.bus, req.at_time_s, n.k, who))

    def _switch(self, req, resp, kind):
        n = self.node
        return self._answer(resp, kind, req.requester,
                            lambda who: n.queue.switch(kind, req.branch, req.at_time_s, n.k, who))

    def _switch_bank(self, req, resp):
        n = self.node
        return self._answer(resp, "switch_bank", req.requester,
                            lambda who: n.queue.switch_bank(req.bank, int(req.steps), req.at_time_s, n.k, who))
