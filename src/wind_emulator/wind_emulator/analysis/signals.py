"""A recorded run as time-major arrays, and its signals by name.

``load_recording(DIR)`` reads a bag directory (docs/architecture.md section 6) in one pass over its MCAP
file (bag/reader.py) and sorts each source's records by time, then stage. It knows these topics
(docs/architecture.md section 4; the .msg files of wind_emulator_interfaces are the reference for the
fields):

- ``DeviceStates`` (``/<host>/states``, bags of ``wind-emulator run --record`` and ``simulate``):
  every device of a host at every recorded exchange, one array per field, index j = device
  ``devices[j]``. Each device becomes one source named by its name, its fields column j of the
  arrays; its bus, model, turbines and rated MVA come from the ``DeviceGroup`` on
  ``/device_hosts`` of the host ``header.frame_id`` (else from any DeviceGroup listing the
  device; rated MVA nan if none does). The messages are not decoded one by one: their CDR bytes
  are stacked and each field read as an (records, devices) numpy array (cdr.field_layout; every
  message of a host has the first one's layout, since its device names do not change);
- ``DeviceState`` (bags made before DeviceStates: ``/wt01/state``, ``/park/wt01/state``, ...):
  a device per topic, named by the messages' ``device`` field (else by the topic); its
  ``/<...>/info`` topic (DeviceInfo) adds the rated MVA. A device that also has a column in a
  DeviceStates topic (a recording of every topic of a live run, where ``/<device>/state`` is the
  decimated copy a live device node publishes for dashboards) is read from the DeviceStates;
- ``BusVoltages`` (``/grid/bus_voltages``), ``BranchFlows`` (``/grid/branch_flows``),
  ``Machines`` (``/grid/machines``): one column per bus, branch or machine id;
- ``GridEvent`` (``/grid/events``): the events, in time order, duplicates dropped (a
  transient-local topic may deliver one event twice).

A device name met twice (two namespaces, or two hosts) is the second time prefixed with the
topic's namespace (``park.wt01``, ``park_2.wt01``). Each source keeps every record: ``stage`` 0
is the solution at t_k, 2 the instant just after an event at t_k (an event step has two records
at the same time). Signals are named::

    <device>.<field>           wt01.p_mw, wt01.generator_speed_pu (each DeviceState float field)
    bus.<id>.v_pu              |V| [pu]; also bus.<id>.angle_rad (referred to the swing or
                               infinite bus angle at t = 0)
    branch.<id>.p_from_mw      also q_from_mvar, p_to_mw, q_to_mvar
    machine.<name>.speed_pu    also angle_rad, p_mw, q_mvar, efd_pu, pm_pu

Grid signals also have a short label, which is accepted wherever a name is (``signal_labels``):

    |V17|, angle(V17)          bus.17.v_pu, bus.17.angle_rad
    P(17->16), Q(17->16)       the flow into the branch from bus 17 to bus 16 at its bus-17 end:
                               p_from_mw / q_from_mvar of a branch 17-16, p_to_mw / q_to_mvar of
                               a branch 16-17; not given where parallel branches make it ambiguous

``select_signal(recording, name)`` returns one as a ``Signal`` (all its records); an unknown
name raises ``SignalError`` listing the closest names. ``Signal.stage0()`` keeps the stage-0
records (one per step) and ``uniform_window`` the uniformly spaced stage-0 samples in a time
window, as a fit needs them.
"""
import difflib
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from mcap_ros2.decoder import DecoderFactory

from grid_bus.events import Event, message_time_s
from wind_emulator.bag.cdr import field_layout
from wind_emulator.bag.errors import BagError
from wind_emulator.bag.reader import BagReader
from wind_emulator.bag.schemas import message_definition
from wind_emulator.bag.mcap_file import McapScanner

PACKAGE = "wind_emulator_interfaces"
DEVICE_STATES = f"{PACKAGE}/msg/DeviceStates"
DEVICE_GROUP = f"{PACKAGE}/msg/DeviceGroup"
DEVICE_STATE = f"{PACKAGE}/msg/DeviceState"
DEVICE_INFO = f"{PACKAGE}/msg/DeviceInfo"
BUS_VOLTAGES = f"{PACKAGE}/msg/BusVoltages"
BRANCH_FLOWS = f"{PACKAGE}/msg/BranchFlows"
MACHINES = f"{PACKAGE}/msg/Machines"
GRID_EVENT = f"{PACKAGE}/msg/GridEvent"

#: DeviceState fields that are not float signals (DeviceStates: its float64[] fields are the signals)
DEVICE_META_FIELDS = ("header", "stamp", "step", "stage", "device", "bus", "n_turbines", "model")
#: float64[] fields of BranchFlows and Machines that become signals
BRANCH_FIELDS = ("p_from_mw", "q_from_mvar", "p_to_mw", "q_to_mvar")
MACHINE_FIELDS = ("angle_rad", "speed_pu", "p_mw", "q_mvar", "efd_pu", "pm_pu")
BUS_FIELDS = ("v_pu", "angle_rad")

#: name suffix -> unit (boundary names carry their unit)
_UNITS = (("_mw", "MW"), ("_mvar", "Mvar"), ("_pu", "pu"), ("_rad", "rad"), ("_deg", "deg"),
          ("_mps", "m/s"), ("_s", "s"), ("slip", "pu"))
#: times closer than this are the same instant [s] (stamps are integer nanoseconds)
TIME_TOL_S = 1e-9


class SignalError(ValueError):
    """A signal name, window or recording cannot be used; the message says why."""


def unit_of(name: str) -> str:
    """Unit of a field or signal name, from its suffix ('' if it has none)."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return unit
    return ""


@dataclass(frozen=True)
class Records:
    """Time, step and stage of the records of one source, sorted by (t, stage)."""

    t_s: np.ndarray    # (n,) sim time [s]
    step: np.ndarray   # (n,) step index k
    stage: np.ndarray  # (n,) 0 = at t_k, 2 = just after an event at t_k

    @property
    def n(self) -> int:
        return int(self.t_s.size)


@dataclass(frozen=True)
class DeviceRecords(Records):
    """The records of one device: its /<device>/state topic, or its column of its host's
    /<host>/states."""

    name: str = ""
    topic: str = ""   # /<device>/state or /<host>/states
    bus: str = ""
    model: str = ""
    n_turbines: int = 0
    rated_mva: float = float("nan")  # one turbine's rating [MVA], from DeviceInfo or DeviceGroup (nan: none)
    fields: dict = field(default_factory=dict)  # field -> (n,) float array


@dataclass(frozen=True)
class TableRecords(Records):
    """Records of a grid topic with one column per bus, branch or machine."""

    topic: str = ""
    ids: tuple = ()
    columns: dict = field(default_factory=dict)  # field -> (n, len(ids)); nan where absent
    ends: dict = field(default_factory=dict)     # branches: id -> (from bus, to bus)


@dataclass(frozen=True)
class Recording:
    """A bag directory loaded into time-major arrays."""

    bag_dir: Path
    devices: dict            # name -> DeviceRecords, in name order
    buses: TableRecords | None
    branches: TableRecords | None
    machines: TableRecords | None
    events: tuple            # grid_bus.events.Event, by time
    n_messages: int          # all messages of the bag
    topics: dict             # topic -> (type, message count)
    run_record: dict         # the bag's wind_emulator record ({} if absent)

    @property
    def t_range_s(self) -> tuple:
        """(first, last) record time over all time-stamped sources [s]."""
        times = [r.t_s for r in self._sources() if r.n]
        if not times:
            return (float("nan"), float("nan"))
        return (min(float(t[0]) for t in times), max(float(t[-1]) for t in times))

    def _sources(self):
        return [*self.devices.values(),
                *(s for s in (self.buses, self.branches, self.machines) if s is not None)]


@dataclass(frozen=True)
class Signal:
    """One named signal: its records (all stages unless selected) and values."""

    name: str
    unit: str
    t_s: np.ndarray
    step: np.ndarray
    stage: np.ndarray
    values: np.ndarray

    def stage0(self) -> "Signal":
        """Only the stage-0 records (the solution at each t_k, one per step)."""
        keep = self.stage == 0
        return Signal(self.name, self.unit, self.t_s[keep], self.step[keep], self.stage[keep],
                      self.values[keep])

    @property
    def label(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name


def _order(t_s, stage):
    """Indices sorting records by time, then stage (stable)."""
    return np.lexsort((stage, t_s))


def _device_name(topic: str, message) -> str:
    name = getattr(message, "device", "")
    if name:
        return name
    parts = [p for p in topic.split("/") if p]
    return parts[-2] if len(parts) >= 2 else topic.strip("/")


def _namespace(topic: str) -> str:
    return topic.rsplit("/", 1)[0]


def _device_records(topic, messages, info) -> DeviceRecords:
    first = messages[0]
    names = [f for f in first.__slots__ if f not in DEVICE_META_FIELDS
             and isinstance(getattr(first, f), float)]
    t = np.array([message_time_s(m) for m in messages])
    step = np.array([m.step for m in messages], dtype=np.int64)
    stage = np.array([m.stage for m in messages], dtype=np.int64)
    order = _order(t, stage)
    values = {f: np.array([getattr(m, f) for m in messages], dtype=float)[order] for f in names}
    return DeviceRecords(t[order], step[order], stage[order], name=_device_name(topic, first),
                         topic=topic, bus=first.bus, model=first.model,
                         n_turbines=int(first.n_turbines),
                         rated_mva=float(info.rated_mva) if info is not None else float("nan"),
                         fields=values)


def _fixed_bytes(layout) -> np.ndarray:
    """The bytes of a message layout (cdr.field_layout) outside its fields and padding: its strings
    and sequence lengths, the same in every message of that layout."""
    fields, padding = layout
    fixed = ~padding
    for offset, dtype, count in fields.values():
        fixed[offset:offset + np.dtype(dtype).itemsize * count] = False
    return fixed


class _Stacked:
    """The messages of one topic as CDR bytes stacked in file order, read a field at a time as a
    (records, count) numpy array (cdr.field_layout) when every message has the first one's
    layout: the same strings and array lengths (a host's device names, a case's bus ids), which
    `uniform` checks byte for byte outside the fields read. The first message is also decoded
    (decode: the topic's decoder), for its strings; `messages` decodes them all (a topic whose
    layout changes)."""

    def __init__(self, topic: str, type_name: str, cdr: bytes, decode, definition: str):
        if not cdr[1] & 1:
            raise BagError(f"{topic}: big-endian CDR {type_name} cannot be read")
        self.topic, self.decode, self.first = topic, decode, decode(cdr)
        # the layout is this installation's definition's: a bag written with another (an older
        # BusVoltages) is decoded message by message, with its own schema
        self.layout = field_layout(type_name, cdr) if definition == message_definition(type_name) else None
        self.size, self.raw, self._block = len(cdr), [cdr], None

    def append(self, cdr: bytes):
        self.raw.append(cdr)

    def uniform(self) -> bool:
        if self.layout is None or any(len(c) != self.size for c in self.raw):
            return False
        fixed, block = _fixed_bytes(self.layout), self.block
        return bool((block[:, fixed] == block[0, fixed]).all())

    @property
    def block(self) -> np.ndarray:
        """(records, bytes) of the messages (all of the first one's size)."""
        if self._block is None:
            self._block = np.frombuffer(b"".join(self.raw), dtype=np.uint8).reshape(-1, self.size)
        return self._block

    def messages(self) -> list:
        return [self.decode(c) for c in self.raw]

    def keep_majority(self, type_name: str) -> int:
        """Keep only the messages of the layout most of them have (the run's own: a stranger's
        sample of other device names or array lengths is left out); how many were left out."""
        if self.uniform():
            return 0
        if self.layout is None:
            raise BagError(f"{self.topic}: its {type_name} messages were written with another definition of the "
                           "type than this installation's")
        sizes = [len(c) for c in self.raw]
        n = len(self.raw)
        self.size = max(set(sizes), key=sizes.count)
        self.raw, self._block = [c for c in self.raw if len(c) == self.size], None
        self.layout = field_layout(type_name, self.raw[0])
        _, which, counts = np.unique(self.block[:, _fixed_bytes(self.layout)], axis=0, return_inverse=True,
                                     return_counts=True)
        self.raw, self._block = [c for c, w in zip(self.raw, which.ravel()) if w == np.argmax(counts)], None
        self.first, self.layout = self.decode(self.raw[0]), field_layout(type_name, self.raw[0])
        return n - len(self.raw)

    def column(self, path: str, rows=slice(None)) -> np.ndarray:
        """(records, count) values of one field of the messages (those of ``rows``, in its order)."""
        offset, dtype, count = self.layout[0][path]
        width = np.dtype(dtype).itemsize * count
        return np.ascontiguousarray(self.block[rows, offset:offset + width]).view(dtype)

    def times(self):
        """(t [s], stage) of every message, from header.stamp and stage."""
        t = self.column("header.stamp.sec")[:, 0] + self.column("header.stamp.nanosec")[:, 0] * 1e-9
        return t, self.column("stage")[:, 0].astype(np.int64)


def _group_metadata(groups) -> dict:
    """host -> {device: (bus, model, n_turbines, rated_mva [MVA])} of DeviceGroup messages (the
    last of each host)."""
    return {g.host: {name: (bus, model, int(n), float(mva)) for name, bus, model, n, mva
                     in zip(g.devices, g.buses, g.models, g.n_turbines, g.rated_mva)}
            for g in groups}


def _host_records(states: _Stacked, metadata: dict) -> list:
    """One DeviceRecords per device of a host's DeviceStates (every message of a host has one
    layout, its device names do not change: messages of another are left out, with a warning);
    metadata from _group_metadata."""
    dropped = states.keep_majority(DEVICE_STATES)
    if dropped:
        warnings.warn(f"{states.topic}: {dropped} DeviceStates message(s) of another layout (device names, array "
                      "lengths) than the topic's others left out: not the run's own (a stranger's sample?)")
    t, stage = states.times()
    order = _order(t, stage)
    t, stage, step = t[order], stage[order], states.column("step", order)[:, 0].astype(np.int64)
    names = [p for p, (_, dtype, _) in states.layout[0].items() if dtype == "<f8"]   # the float64[] fields
    values = {f: states.column(f, order) for f in names}                            # (records, devices)
    own = metadata.get(states.first.header.frame_id, {})
    records = []
    for j, device in enumerate(states.first.devices):
        bus, model, n_turbines, rated_mva = own.get(device) or next(
            (m[device] for m in metadata.values() if device in m), ("", "", 0, float("nan")))
        records.append(DeviceRecords(t, step, stage, name=device, topic=states.topic, bus=bus,
                                     model=model, n_turbines=n_turbines, rated_mva=rated_mva,
                                     fields={f: v[:, j] for f, v in values.items()}))
    return records


def _table_records(stacked: _Stacked, id_field, fields) -> TableRecords:
    """Columns of a grid topic; ids in order of first appearance, nan where a message lacks
    one. Read a field at a time from the stacked bytes when every message has the same ids (a
    live run's: 1,000 buses and branches decoded message by message took most of a 20 s read)."""
    topic = stacked.topic
    if stacked.uniform():
        first = stacked.first
        t, stage = stacked.times()
        order = _order(t, stage)
        ends = {i: (f, b) for i, f, b in zip(first.branch_ids, first.from_bus, first.to_bus)} \
            if id_field == "branch_ids" else {}
        return TableRecords(t[order], stacked.column("step", order)[:, 0].astype(np.int64), stage[order], topic=topic,
                            ids=tuple(getattr(first, id_field)),
                            columns={f: stacked.column(f, order).astype(float) for f in fields}, ends=ends)
    messages = stacked.messages()
    ids, index, ends = [], {}, {}
    for m in messages:
        for j, i in enumerate(getattr(m, id_field)):
            if i not in index:
                index[i] = len(ids)
                ids.append(i)
                if id_field == "branch_ids":
                    ends[i] = (m.from_bus[j], m.to_bus[j])
    n = len(messages)
    t = np.array([message_time_s(m) for m in messages])
    step = np.array([m.step for m in messages], dtype=np.int64)
    stage = np.array([m.stage for m in messages], dtype=np.int64)
    columns = {f: np.full((n, len(ids)), np.nan) for f in fields}
    for r, m in enumerate(messages):
        cols = [index[i] for i in getattr(m, id_field)]
        for f in fields:
            columns[f][r, cols] = getattr(m, f)
    order = _order(t, stage)
    return TableRecords(t[order], step[order], stage[order], topic=topic, ids=tuple(ids),
                        columns={f: c[order] for f, c in columns.items()}, ends=ends)


def _bus_records(stacked: _Stacked) -> TableRecords:
    raw = _table_records(stacked, "bus_ids", ("v_re_pu", "v_im_pu"))
    v = raw.columns["v_re_pu"] + 1j * raw.columns["v_im_pu"]
    columns = dict(raw.columns, v_pu=np.abs(v), angle_rad=np.angle(v))
    return TableRecords(raw.t_s, raw.step, raw.stage, topic=raw.topic, ids=raw.ids, columns=columns)


#: the array topics read as stacked bytes (_Stacked)
STACKED = (DEVICE_STATES, BUS_VOLTAGES, BRANCH_FLOWS, MACHINES)


def _read_bag(mcap_path):
    """One pass over a bag's MCAP file: ({topic: decoded messages} of every topic but the
    STACKED ones, {topic: _Stacked} of those, {topic: (type, message count)}), topics in the
    order of their first message."""
    factory = DecoderFactory()
    decoders = {}                      # channel id -> decoder (None: no ros2msg schema)
    decoded, raw, topics = {}, {}, {}
    for channel, schema, record in McapScanner(mcap_path).channel_messages():
        if channel is None:            # a metadata record (the run record is read apart)
            continue
        if channel.id not in decoders:
            decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
        topic, type_name, decode = channel.topic, schema.name if schema else "", decoders[channel.id]
        topics[topic] = (type_name, topics.get(topic, (type_name, 0))[1] + 1)
        if topic in raw:
            raw[topic].append(record.data)
        elif decode is None:
            raise BagError(f"{mcap_path}: topic {topic}: no ros2msg schema to decode its messages")
        elif type_name in STACKED:
            raw[topic] = _Stacked(topic, type_name, record.data, decode, schema.data.decode())
        else:
            decoded.setdefault(topic, []).append(decode(record.data))
    return decoded, raw, topics


def _topic_path(topic: str) -> str:
    """A topic's namespace as a name prefix: /park/wt01/state -> park.wt01, /park/states -> park."""
    return topic.strip("/").rsplit("/", 1)[0].replace("/", ".")


def _add_device(devices: dict, record: DeviceRecords, alias: str):
    """Add a device under its name, or under ``alias`` if the name is taken (the same device
    name under two namespaces or hosts)."""
    if record.name in devices:
        record = replace(record, name=alias)
    devices[record.name] = record


def load_recording(bag_dir) -> Recording:
    """Read a bag directory into a Recording (see the module docstring).

    Raises BagError (wind_emulator.bag.errors) if the directory or its MCAP file cannot be
    read.
    """
    reader = BagReader(bag_dir)
    by_topic, stacked, topics = _read_bag(reader.mcap_path)
    types = {topic: kind for topic, (kind, _) in topics.items()}
    infos = {_namespace(topic): msgs[-1] for topic, msgs in by_topic.items()
             if types[topic] == DEVICE_INFO}
    groups = _group_metadata(m for topic, msgs in by_topic.items() if types[topic] == DEVICE_GROUP
                             for m in msgs)
    devices, buses, branches, machines, events = {}, None, None, None, []
    for topic, kind in types.items():
        if kind == DEVICE_STATES:
            for record in _host_records(stacked[topic], groups):
                _add_device(devices, record, f"{_topic_path(topic)}.{record.name}")
    every_step = set(devices)        # a /<device>/state beside its host's /<host>/states is a decimated copy
    for topic, kind in types.items():
        messages = by_topic.get(topic)
        if kind == DEVICE_STATE:
            record = _device_records(topic, messages, infos.get(_namespace(topic)))
            if record.name not in every_step:
                _add_device(devices, record, _topic_path(topic))
        elif kind == BUS_VOLTAGES and buses is None:
            buses = _bus_records(stacked[topic])
        elif kind == BRANCH_FLOWS and branches is None:
            branches = _table_records(stacked[topic], "branch_ids", BRANCH_FIELDS + ("closed",))
        elif kind == MACHINES and machines is None:
            machines = _table_records(stacked[topic], "names", MACHINE_FIELDS)
        elif kind == GRID_EVENT:
            events += [Event.of_message(m) for m in messages]
    unique = sorted(set(events), key=lambda e: (e.t_s, events.index(e)))
    return Recording(bag_dir=Path(bag_dir), devices=dict(sorted(devices.items())), buses=buses,
                     branches=branches, machines=machines, events=tuple(unique),
                     n_messages=sum(n for _, n in topics.values()), topics=topics,
                     run_record=reader.run_record())


def _catalogue(recording: Recording) -> dict:
    """Signal name -> (records, values getter) for every signal of the recording."""
    names = {}
    for dev_name, dev in recording.devices.items():
        for f, values in dev.fields.items():
            names[f"{dev_name}.{f}"] = (dev, values)
    for prefix, table, fields in (("bus", recording.buses, BUS_FIELDS),
                                  ("branch", recording.branches, BRANCH_FIELDS),
                                  ("machine", recording.machines, MACHINE_FIELDS)):
        if table is None:
            continue
        for j, ident in enumerate(table.ids):
            for f in fields:
                names[f"{prefix}.{ident}.{f}"] = (table, table.columns[f][:, j])
    return names


def signal_labels(recording: Recording) -> dict:
    """Short label -> signal name of the grid signals (module docstring): |V<bus>|,
    angle(V<bus>), and P(a->b), Q(a->b) where exactly one branch joins a and b."""
    labels = {}
    if recording.buses is not None:
        for ident in recording.buses.ids:
            labels[f"|V{ident}|"] = f"bus.{ident}.v_pu"
            labels[f"angle(V{ident})"] = f"bus.{ident}.angle_rad"
    if recording.branches is not None:
        ends = recording.branches.ends
        pairs = [frozenset(ab) for ab in ends.values()]
        for ident, (a, b) in ends.items():
            if pairs.count(frozenset((a, b))) != 1:
                continue                  # parallel branches: only their ids tell them apart
            for side, (x, y) in (("from", (a, b)), ("to", (b, a))):
                labels[f"P({x}->{y})"] = f"branch.{ident}.p_{side}_mw"
                labels[f"Q({x}->{y})"] = f"branch.{ident}.q_{side}_mvar"
    return labels


def labels_by_name(recording: Recording) -> dict:
    """Signal name -> its short label (signal_labels inverted: each name has at most one)."""
    return {name: label for label, name in signal_labels(recording).items()}


def signal_label(recording: Recording, name: str) -> str:
    """The short label of a signal name, or the name where it has none."""
    return labels_by_name(recording).get(name, name)


def signal_names(recording: Recording) -> list:
    """All signal names of a recording: devices first, then buses, branches, machines."""
    return list(_catalogue(recording))


def device_signal_names(recording: Recording) -> list:
    """The ``<device>.<field>`` names, device by device."""
    return [f"{name}.{f}" for name, dev in recording.devices.items() for f in dev.fields]


def select_signal(recording: Recording, name: str) -> Signal:
    """The signal called ``name`` (all its records); SignalError naming close matches if
    there is none."""
    catalogue = _catalogue(recording)
    name = signal_labels(recording).get(name, name)
    if name not in catalogue:
        close = difflib.get_close_matches(name, catalogue, n=5, cutoff=0.6)
        if not close:  # e.g. a field given without its device: match on the last part
            tail = name.rsplit(".", 1)[-1]
            close = [n for n in catalogue if n.rsplit(".", 1)[-1] == tail][:5]
        hint = f"close matches: {', '.join(close)}" if close else \
            f"known signals include: {', '.join(list(catalogue)[:8])}"
        raise SignalError(f"{recording.bag_dir}: unknown signal {name!r}; {hint} "
                          f"({len(catalogue)} signals; names are <device>.<field>, "
                          f"bus.<id>.v_pu, branch.<id>.p_from_mw, machine.<name>.speed_pu, or labels "
                          f"such as |V17| and P(17->16); `wind-emulator analyze DIR --list-signals` lists them)")
    source, values = catalogue[name]
    return Signal(name, unit_of(name), source.t_s, source.step, source.stage, values)


def uniform_window(signal: Signal, t0_s: float, t1_s: float, min_samples: int = 8):
    """The stage-0 samples of a signal with t0_s <= t <= t1_s, checked to be uniformly spaced.

    At an event step the stage-0 record is the solution before the event: a window that
    starts at an event's time begins with that pre-event sample (a jump, for algebraic
    quantities such as P or V); start it one step later to fit only the post-event response.

    Returns
    -------
    t_s, values : ndarray (N,)
    dt_s : float  sample period [s]

    Raises SignalError if the window is empty or reversed, not inside the record, holds fewer
    than ``min_samples`` samples, or has a gap (a missing step).
    """
    s0 = signal.stage0()
    if s0.t_s.size == 0:
        raise SignalError(f"signal {signal.name} has no stage-0 records")
    first, last = float(s0.t_s[0]), float(s0.t_s[-1])
    if not t1_s > t0_s:
        raise SignalError(f"window [{t0_s:g}, {t1_s:g}] s of {signal.name} is empty: "
                          f"T1 must be greater than T0")
    if t0_s < first - TIME_TOL_S or t1_s > last + TIME_TOL_S:
        raise SignalError(f"window [{t0_s:g}, {t1_s:g}] s is not inside the record of "
                          f"{signal.name}, [{first:g}, {last:g}] s")
    keep = (s0.t_s >= t0_s - TIME_TOL_S) & (s0.t_s <= t1_s + TIME_TOL_S)
    t, y = s0.t_s[keep], s0.values[keep]
    if t.size < min_samples:
        raise SignalError(f"window [{t0_s:g}, {t1_s:g}] s of {signal.name} holds {t.size} "
                          f"stage-0 samples; at least {min_samples} are needed")
    dt = np.diff(t)
    dt_s = float(np.median(dt))
    bad = np.flatnonzero(np.abs(dt - dt_s) > max(1e-6 * dt_s, TIME_TOL_S))
    if bad.size:
        raise SignalError(f"{signal.name} is not uniformly sampled in [{t0_s:g}, {t1_s:g}] s: "
                          f"sample spacing {dt[bad[0]]:.9g} s at t = {t[bad[0]]:.9g} s, "
                          f"median {dt_s:.9g} s ({bad.size} irregular intervals)")
    if not np.all(np.isfinite(y)):
        raise SignalError(f"{signal.name} has non-finite values in [{t0_s:g}, {t1_s:g}] s")
    return t, y, dt_s


def stage0_table(recording: Recording, names):
    """Stage-0 values of several signals on one time column, rows matched by time stamp.

    Returns
    -------
    t_s : ndarray (n,)  the union of the signals' stage-0 times, sorted [s]
    values : ndarray (n, len(names))  nan where a signal has no record at that time
    signals : list of Signal
    """
    signals = [select_signal(recording, n).stage0() for n in names]
    keys = [np.round(s.t_s * 1e9).astype(np.int64) for s in signals]  # stamps are whole ns
    all_keys = np.unique(np.concatenate(keys)) if keys else np.zeros(0, np.int64)
    values = np.full((all_keys.size, len(signals)), np.nan)
    for j, (key, s) in enumerate(zip(keys, signals)):
        values[np.searchsorted(all_keys, key), j] = s.values
    return all_keys * 1e-9, values, signals
