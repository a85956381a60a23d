"""Exact length of a CDR-serialized ROS 2 message, walked from its .msg definition.

``rclpy.serialization.serialize_message`` returns rmw_serialize's buffer, whose length is
Fast DDS's *estimated* serialized size, an upper bound: an empty ``float64[]`` field, for
example, is estimated with alignment padding the serializer does not write, so an empty
StepCommand comes back as 100 bytes of which the last 28 are uninitialised. Readers that check
the length (rosbags: "CDR message size mismatch") reject such a message, so
``BagWriter.write`` cuts it to the length computed here. (Bytes taken from a ``raw=True``
subscription have the exact length already.) `field_layout` and `encode_rows` use the same
walk to write many messages of one layout at once (the offline bag writer).

Plain CDR as Fast DDS writes it for ROS 2: a 4-byte encapsulation header, then the fields in
order, each primitive aligned to its size relative to the end of the header; a string is a
uint32 length (counting its NUL) and its bytes; a sequence is a uint32 element count and its
elements (no alignment when it is empty); a fixed array is its elements.
"""
import functools
import struct

import numpy as np

from .errors import BagError
from .schemas import base_type, fields

HEADER_SIZE = 4
_PRIMITIVE_SIZES = {"bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1, "int16": 2,
                    "uint16": 2, "int32": 4, "uint32": 4, "float32": 4, "int64": 8,
                    "uint64": 8, "float64": 8}
_U32 = struct.Struct("<I").unpack_from

# operations of a compiled type: (kind, argument, count)
_PRIMITIVES = 0  # count primitives of size argument
_STRINGS = 1  # count strings
_SEQUENCE = 2  # a sequence of primitives of size argument
_STRING_SEQUENCE = 3  # a sequence of strings
_NESTED_SEQUENCE = 4  # a sequence of the compiled type argument
_NESTED_ARRAY = 5  # count elements of the compiled type argument


def _append(ops: list, op: tuple) -> None:
    """Append an operation, merging runs of equal-size primitives (no padding between)."""
    if op[0] == _PRIMITIVES and ops and ops[-1][0] == _PRIMITIVES and ops[-1][1] == op[1]:
        ops[-1] = (_PRIMITIVES, op[1], ops[-1][2] + op[2])
    else:
        ops.append(op)


@functools.cache
def _compile(type_name: str) -> tuple:
    ops: list = []
    for field_type, name in fields(type_name):
        base = base_type(field_type)
        suffix = field_type[len(field_type.split("[", 1)[0]):]
        fixed = suffix[1:-1] if suffix and suffix[1:-1].isdigit() else None
        sequence = bool(suffix) and fixed is None
        count = int(fixed) if fixed else 1
        if base in _PRIMITIVE_SIZES:
            size = _PRIMITIVE_SIZES[base]
            _append(ops, (_SEQUENCE, size, 1) if sequence else (_PRIMITIVES, size, count))
        elif base == "string":
            _append(ops, (_STRING_SEQUENCE, None, 1) if sequence else (_STRINGS, None, count))
        elif base == "wstring":
            raise BagError(f"{type_name}.{name}: wstring fields are not supported")
        else:
            nested = _compile(base)
            if sequence:
                _append(ops, (_NESTED_SEQUENCE, nested, 1))
            elif fixed:
                _append(ops, (_NESTED_ARRAY, nested, count))
            else:
                for op in nested:
                    _append(ops, op)
    if not ops:  # rosidl gives an empty message one uint8 member
        ops.append((_PRIMITIVES, 1, 1))
    return tuple(ops)


def _walk(ops: tuple, data: bytes, pos: int) -> int:
    """Position after the fields of ``ops`` starting at ``pos`` (relative to the header end)."""
    for kind, argument, count in ops:
        if kind == _PRIMITIVES:
            pos = (pos + argument - 1) & -argument
            pos += argument * count
        elif kind == _STRINGS:
            for _ in range(count):
                pos = (pos + 3) & -4
                pos += 4 + _U32(data, HEADER_SIZE + pos)[0]
        elif kind == _NESTED_ARRAY:
            for _ in range(count):
                pos = _walk(argument, data, pos)
        else:
            pos = (pos + 3) & -4
            n = _U32(data, HEADER_SIZE + pos)[0]
            pos += 4
            if kind == _SEQUENCE:
                if n:
                    pos = (pos + argument - 1) & -argument
                    pos += argument * n
            elif kind == _STRING_SEQUENCE:
                for _ in range(n):
                    pos = (pos + 3) & -4
                    pos += 4 + _U32(data, HEADER_SIZE + pos)[0]
            else:
                for _ in range(n):
                    pos = _walk(argument, data, pos)
    return pos


@functools.cache
def length_function(type_name: str):
    """A function ``f(data) -> int``: the exact length of a CDR message of ``type_name``."""
    ops = _compile(type_name)

    def length(data: bytes) -> int:
        try:
            end = HEADER_SIZE + _walk(ops, data, 0)
        except struct.error:
            end = len(data) + 1
        if end > len(data):
            raise BagError(f"{len(data)}-byte CDR data is too short for a {type_name}")
        return end

    return length


_NUMPY_TYPES = {"bool": "u1", "byte": "u1", "char": "u1", "int8": "i1", "uint8": "u1", "int16": "<i2",
                "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "float32": "<f4", "int64": "<i8",
                "uint64": "<u8", "float64": "<f8"}


def field_layout(type_name: str, data: bytes) -> tuple[dict, np.ndarray]:
    """Where the primitive fields of one CDR message of ``type_name`` sit in ``data``.

    Returns ({field path: (byte offset in data, numpy dtype, element count)} for every primitive
    field, fixed array and primitive sequence (nested fields as ``stamp.sec``), and a bool mask of
    the alignment padding bytes). String lengths and sequence counts are those of this message,
    so the layout holds for every message whose strings and sequence lengths are the same.
    """
    layout = {}
    padding = np.zeros(len(data), dtype=bool)

    def align(pos: int, size: int) -> int:
        aligned = (pos + size - 1) & -size
        padding[HEADER_SIZE + pos:HEADER_SIZE + aligned] = True
        return aligned

    def walk(name: str, pos: int, prefix: str) -> int:
        for field_type, field_name in fields(name):
            base = base_type(field_type)
            suffix = field_type[len(field_type.split("[", 1)[0]):]
            fixed = suffix[1:-1] if suffix and suffix[1:-1].isdigit() else None
            path = prefix + field_name
            if base in _PRIMITIVE_SIZES and not suffix or fixed and base in _PRIMITIVE_SIZES:
                size, count = _PRIMITIVE_SIZES[base], int(fixed or 1)
                pos = align(pos, size)
                layout[path] = (HEADER_SIZE + pos, _NUMPY_TYPES[base], count)
                pos += size * count
            elif base == "string" and not suffix:
                pos = align(pos, 4)
                pos += 4 + _U32(data, HEADER_SIZE + pos)[0]
            elif suffix and not fixed:
                pos = align(pos, 4)
                n = _U32(data, HEADER_SIZE + pos)[0]
                pos += 4
                if base in _PRIMITIVE_SIZES:
                    size = _PRIMITIVE_SIZES[base]
                    if n:
                        pos = align(pos, size)
                    layout[path] = (HEADER_SIZE + pos, _NUMPY_TYPES[base], n)
                    pos += size * n
                elif base == "string":
                    for _ in range(n):
                        pos = align(pos, 4)
                        pos += 4 + _U32(data, HEADER_SIZE + pos)[0]
                else:
                    raise BagError(f"{name}.{field_name}: sequences of messages have no fixed layout")
            elif not suffix:
                pos = walk(base, pos, path + ".")
            else:
                raise BagError(f"{name}.{field_name}: arrays of {base} have no fixed layout")
        return pos

    end = HEADER_SIZE + walk(type_name, 0, "")
    if end != len(data):
        raise BagError(f"{type_name}: layout ends at byte {end}, the message has {len(data)}")
    return layout, padding


class RowEncoder:
    """The CDR layout of the messages of one topic that differ from ``prototype`` (the exact CDR
    bytes of one of them) only in primitive fields: every message keeps the prototype's strings
    and sequence lengths. BagWriter.write_rows fills many rows of it at once."""

    def __init__(self, type_name: str, prototype: bytes):
        self.type_name = type_name
        self.layout, padding = field_layout(type_name, prototype)
        self.prototype = np.frombuffer(prototype, dtype=np.uint8).copy()
        self.prototype[padding] = 0     # the serializer leaves padding uninitialised: bags are reproducible

    @property
    def size(self) -> int:
        return self.prototype.size

    @property
    def key(self):
        """Equal for topics whose fields sit at the same offsets (their values can go in together)."""
        return self.type_name, self.size, tuple(self.layout.items())
