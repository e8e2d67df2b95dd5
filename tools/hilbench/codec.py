"""The bench's CAN protocol in Python: the one codec of the tools.

The message table (ids, DLCs, E2E data ids, signals) is read from
common/protocol/hil_bench.dbc, which tests/protocol/dbc_agreement_test.cpp binds
to the C++ field tables of common/protocol/messages.hpp; nothing here repeats a
bit position. What the C++ codec does, this does the same way, and
tests/protocol/decode_candump_test.py checks it against the C++ encoder and
decoder bit for bit:

  scaling   encode rounds to nearest, ties away from zero (std::round), and
            saturates at the signal's [min|max] ("saturated"; NaN/inf send the
            signal's VAL_ "NotAvailable" raw where it has one, else 0 clamped
            into range, "not_finite"); decode is raw / 10^k for a factor
            10^-k, one correctly rounded division, so the doubles are the C++ ones
  CRC-8     SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF) over [data id low,
            data id high, bytes 1..DLC-1] into byte 0
  counter   4 bits at bits 8..11, mod 16 (counter_of, next_counter,
            counter_delta); E2eChecker classifies a stream as e2e.hpp does

Message semantics beyond the DBC stay with the caller: FaultInject mode 0 sends
delta 1.0, status messages carry the sender's protocol version.
Standard library only.
"""

import math
import os
import re
from collections import OrderedDict

DEFAULT_DBC = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                            "..", "common", "protocol", "hil_bench.dbc"))

CAN_EFF_FLAG = 0x80000000
CAN_RTR_FLAG = 0x40000000
CAN_ERR_FLAG = 0x20000000
MAX_STANDARD_ID = 0x7FF
NODE_MASK = 0x00F  # id = message_id << 4 | node_id

# E2E results, named as E2eResult's ToString in e2e.hpp.
NEW_DATA = ("ok", "ok_some_lost")
REJECTED = ("wrong_sequence", "bad_crc", "bad_length", "unknown_id", "out_of_range")

# Encode statuses, worst last (EncodeStatus in messages.hpp).
ENCODE_STATUSES = ("ok", "saturated", "not_finite")


# --- E2E counter -----------------------------------------------------------------------

COUNTER_MODULUS = 16


def counter_of(sequence):
    """The 4-bit counter a sequence number maps to (n mod 16)."""
    return sequence % COUNTER_MODULUS


def next_counter(counter):
    return counter_of(counter + 1)


def counter_delta(a, b):
    """How far counter b is ahead of a, mod 16 (0 = same counter)."""
    return counter_of(b - a)


class E2eChecker:
    """Receiver-side counter check of one stream (one id), as e2e.hpp's E2eChecker."""

    def __init__(self, max_delta=2):
        self.max_delta = max(1, min(max_delta, COUNTER_MODULUS - 1))
        self.last = None
        self.last_digest = None  # CRC byte of the last accepted frame
        self.candidate = None  # counter of the last out-of-sequence frame

    def check(self, counter, digest=None):
        """digest: the frame's CRC byte (byte 0); a same-counter frame with another one is a
        conflict (wrong_sequence), not a repeat. None: no content check."""
        if self.last is None:
            self.last, self.last_digest = counter, digest
            return "ok"
        delta = counter_delta(self.last, counter)
        if delta == 0:
            same = digest is None or self.last_digest is None or digest == self.last_digest
            return "repeated" if same else "wrong_sequence"
        if delta <= self.max_delta:
            self.last, self.last_digest, self.candidate = counter, digest, None
            return "ok" if delta == 1 else "ok_some_lost"
        # Resynchronise only when the next frame continues from the stray one.
        if self.candidate is not None and counter == next_counter(self.candidate):
            self.last, self.last_digest, self.candidate = counter, digest, None
            return "ok"
        self.candidate = counter
        return "wrong_sequence"


# --- CRC-8 SAE J1850 -------------------------------------------------------------------

def _crc8_table():
    table = []
    for i in range(256):
        crc = i
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return table


_CRC8_TABLE = _crc8_table()


def crc8(data, init=0xFF):
    crc = init
    for b in data:
        crc = _CRC8_TABLE[crc ^ b]
    return crc ^ 0xFF


def e2e_crc(data_id, payload):
    """CRC of a frame's payload under its data id: over [id low, id high, bytes 1..]."""
    return crc8(bytes([data_id & 0xFF, data_id >> 8]) + bytes(payload[1:]))


# --- scaling ---------------------------------------------------------------------------

def round_half_away(x):
    """std::round: nearest integer, ties away from zero (x - floor(x) is exact)."""
    r = math.floor(x)
    frac = x - r
    if frac > 0.5 or (frac == 0.5 and x > 0):
        r += 1
    return r


def _power_of_ten_inverse(factor):
    """10^k when factor is 10^-k (k >= 0), else None."""
    if factor <= 0 or factor > 1:
        return None
    inverse = round(1.0 / factor)
    text = str(inverse)
    if text == "1" + "0" * (len(text) - 1) and abs(1.0 / factor - inverse) < 1e-9 * inverse:
        return float(inverse)
    return None


# --- the message table (from the DBC) --------------------------------------------------

class Signal:
    def __init__(self, name, start, length, little_endian, signed, factor, offset, lo, hi,
                 unit="", receivers=()):
        self.name, self.start, self.length = name, start, length
        self.little_endian, self.signed = little_endian, signed
        self.factor, self.offset, self.min, self.max = factor, offset, lo, hi
        self.unit, self.receivers = unit, list(receivers)
        self.choices = {}
        # raw per physical unit: a factor 10^-k is applied as a division by the exact 10^k
        self.scale = _power_of_ten_inverse(factor) if offset == 0 else None
        per_unit = self.scale if self.scale is not None else 1.0 / factor
        self.raw_min = int(round(lo * per_unit))
        self.raw_max = int(round(hi * per_unit))

    def is_integer(self):
        return self.factor == 1 and self.offset == 0

    def raw(self, word):
        """The signal's raw value in a little-endian payload word (sign-extended)."""
        if not self.little_endian:
            raise ValueError(f"{self.name}: Motorola byte order is not supported")
        value = (word >> self.start) & ((1 << self.length) - 1)
        if self.signed and value >> (self.length - 1):
            value -= 1 << self.length
        return value

    def not_available_raw(self):
        """The raw value VAL_ names "NotAvailable" (a scaled signal's NaN), or None."""
        if self.is_integer():
            return None
        for raw, name in self.choices.items():
            if name == "NotAvailable":
                return raw
        return None

    def physical(self, raw):
        if self.is_integer():
            return raw
        if raw == self.not_available_raw():
            return math.nan
        if self.scale is not None:
            return raw / self.scale
        return raw * self.factor + self.offset

    def in_range(self, raw):
        # An integer signal's VAL_ table is all it may be; a scaled signal's
        # names special values beside its range ("NotAvailable").
        if raw in self.choices:
            return True
        if self.choices and self.is_integer():
            return False
        if (self.min, self.max) == (0.0, 0.0):  # DBC for "no limits"
            return True
        return self.raw_min <= raw <= self.raw_max

    def to_raw(self, value):
        """(raw, status) as the C++ encoder: integers as given (they must fit the field),
        physical values rounded and saturated at [min|max]."""
        if self.is_integer():
            raw = int(value)
            lo, hi = ((-(1 << (self.length - 1)), (1 << (self.length - 1)) - 1) if self.signed
                      else (0, (1 << self.length) - 1))
            if not lo <= raw <= hi:
                raise ValueError(f"{self.name} = {value} does not fit {self.length} bits")
            return raw, "ok"
        if not math.isfinite(value):
            na = self.not_available_raw()
            if na is not None:
                return na, "not_finite"
            return min(max(0, self.raw_min), self.raw_max), "not_finite"
        per_unit = self.scale if self.scale is not None else 1.0 / self.factor
        raw = round_half_away((value - self.offset) * per_unit)
        if raw < self.raw_min:
            return self.raw_min, "saturated"
        if raw > self.raw_max:
            return self.raw_max, "saturated"
        return raw, "ok"


class Message:
    def __init__(self, frame_id, name, dlc, sender):
        self.frame_id, self.name, self.dlc, self.sender = frame_id, name, dlc, sender
        self.signals = []
        self.data_id = None

    def signal(self, name):
        for s in self.signals:
            if s.name == name:
                return s
        raise KeyError(f"{self.name} has no signal {name!r}")


class Dbc:
    """The messages of hil_bench.dbc: VERSION, BO_, SG_, BA_ "E2EDataId", VAL_ lines."""

    _BO = re.compile(r"^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)")
    _SG = re.compile(r"^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)"
                     r"\s*\[([^|]+)\|([^\]]+)\]\s*\"([^\"]*)\"\s*(.*)$")
    _BA = re.compile(r'^BA_\s+"E2EDataId"\s+BO_\s+(\d+)\s+(\d+)\s*;')
    _VAL = re.compile(r"^VAL_\s+(\d+)\s+(\w+)\s+(.*);")
    _VERSION = re.compile(r'^VERSION\s+"([^"]*)"')

    def __init__(self, path=DEFAULT_DBC):
        self.path = path
        self.version = ""
        self.messages = OrderedDict()  # node-0 id -> Message
        self._parse(path)

    def _parse(self, path):
        current = None
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                line = line.rstrip("\r\n")
                m = self._VERSION.match(line)
                if m:
                    self.version = m.group(1)
                    continue
                m = self._BO.match(line)
                if m:
                    current = Message(int(m.group(1)), m.group(2), int(m.group(3)), m.group(4))
                    self.messages[current.frame_id] = current
                    continue
                m = self._SG.match(line)
                if m and current is not None:
                    current.signals.append(Signal(
                        m.group(1), int(m.group(2)), int(m.group(3)), m.group(4) == "1",
                        m.group(5) == "-", float(m.group(6)), float(m.group(7)),
                        float(m.group(8)), float(m.group(9)), m.group(10),
                        [r.strip() for r in m.group(11).split(",") if r.strip()]))
                    continue
                if not line.strip():
                    current = None
                m = self._BA.match(line)
                if m:
                    self.messages[int(m.group(1))].data_id = int(m.group(2))
                    continue
                m = self._VAL.match(line)
                if m and int(m.group(1)) in self.messages:
                    pairs = re.findall(r'(-?\d+)\s+"([^"]*)"', m.group(3))
                    msg = self.messages[int(m.group(1))]
                    msg.signal(m.group(2)).choices = {int(k): v for k, v in pairs}

    def message(self, name):
        for msg in self.messages.values():
            if msg.name == name:
                return msg
        raise KeyError(f"no message {name!r} in {self.path}")

    def message_of(self, can_id):
        """The message an 11-bit id carries (any node), or None."""
        if can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG | CAN_RTR_FLAG) or can_id > MAX_STANDARD_ID:
            return None
        return self.messages.get(can_id & ~NODE_MASK & MAX_STANDARD_ID)

    def signal_names(self):
        names = []
        for msg in self.messages.values():
            for s in msg.signals:
                if s.name not in names:
                    names.append(s.name)
        return names


# --- encode / decode -------------------------------------------------------------------

def encode(msg, values, node=0, counter=0):
    """(can_id, data, status) as the C++ Encode builds the frame: every signal of
    `values` ({name: value}: physical for scaled signals, integers otherwise, flags
    by their one-bit signals; absent ones 0), the counter mod 16, then the CRC.
    status is the worst of "ok", "saturated", "not_finite"."""
    if not 0 <= node <= NODE_MASK:
        raise ValueError(f"node id {node} is not 0..15")
    unknown = set(values) - {s.name for s in msg.signals} - {"Crc", "Counter"}
    if unknown:
        raise KeyError(f"{msg.name} has no signal(s) {', '.join(sorted(unknown))}")
    word, status = 0, "ok"
    for s in msg.signals:
        if s.name == "Crc":
            continue
        value = counter_of(counter) if s.name == "Counter" else values.get(s.name, 0)
        raw, st = s.to_raw(value)
        status = max(status, st, key=ENCODE_STATUSES.index)
        word |= (raw & ((1 << s.length) - 1)) << s.start
    data = bytearray(word.to_bytes(8, "little")[:msg.dlc])
    if msg.data_id is not None:
        data[0] = e2e_crc(msg.data_id, data)
    return msg.frame_id | node, bytes(data), status


def decode(dbc, can_id, data):
    """(message name, status, {signal: value}) without the counter check: status is
    ok, unknown_id, bad_length, bad_crc or out_of_range (values are given for ok and
    out_of_range)."""
    msg = dbc.message_of(can_id)
    if msg is None:
        return "", "unknown_id", {}
    if len(data) != msg.dlc:
        return msg.name, "bad_length", {}
    if msg.data_id is not None and (len(data) < 2 or data[0] != e2e_crc(msg.data_id, data)):
        return msg.name, "bad_crc", {}
    word = int.from_bytes(data, "little")
    values, in_range = {}, True
    for s in msg.signals:
        raw = s.raw(word)
        values[s.name] = s.physical(raw)
        in_range = in_range and s.in_range(raw)
    return msg.name, "ok" if in_range else "out_of_range", values


class Decoder:
    """decode() plus the E2E counter check per id, as a receiver of every stream."""

    def __init__(self, dbc, max_delta=3):
        self.dbc = dbc
        self.max_delta = max_delta
        self.streams = {}  # can_id -> E2eChecker

    def decode(self, can_id, data, kind="data"):
        """(message name, status, {signal: value}); kind is parse_candump_line's."""
        if kind != "data":
            return "", kind, {}
        name, status, values = decode(self.dbc, can_id, data)
        if status == "ok" and "Counter" in values:
            checker = self.streams.setdefault(can_id, E2eChecker(self.max_delta))
            status = checker.check(values["Counter"], data[0])
        return name, status, values


# --- frames as text and on the wire ----------------------------------------------------

_CANDUMP_LINE = re.compile(r"^\s*\((\d+(?:\.\d+)?)\)\s+(\S+)\s+([0-9A-Fa-f]+)(##?)(\S*)\s*$")


def parse_candump_line(line):
    """(time text, interface, can_id with flags, data bytes, kind) of a `candump -L`
    line, or None. kind: data, fd_frame, remote_frame or error_frame."""
    m = _CANDUMP_LINE.match(line)
    if not m:
        return None
    time_s, iface, id_hex, sep, rest = m.groups()
    can_id = int(id_hex, 16)
    if len(id_hex) > 3 and not can_id & CAN_ERR_FLAG:
        can_id |= CAN_EFF_FLAG  # 8 hex digits: extended id
    if sep == "##":
        return time_s, iface, can_id, b"", "fd_frame"
    if rest.upper().startswith("R"):
        return time_s, iface, can_id, b"", "remote_frame"
    rest = rest.split("_")[0]  # classic frame with len8_dlc suffix
    try:
        data = bytes.fromhex(rest.replace(".", ""))
    except ValueError:
        return None
    if can_id & CAN_ERR_FLAG:
        return time_s, iface, can_id, data, "error_frame"
    return time_s, iface, can_id, data, "data"


def cansend_text(can_id, data):
    """The `cansend IFACE ID#DATA` argument of a standard frame."""
    return f"{can_id:03X}#{bytes(data).hex().upper()}"


def parse_cansend_text(text):
    """(can_id, data) of a `ID#DATA` argument."""
    id_hex, _, data_hex = text.strip().partition("#")
    return int(id_hex, 16), bytes.fromhex(data_hex)


def frame_bits(dlc):
    """Worst-case bits of a classic 11-bit data frame with `dlc` bytes, stuff bits and
    interframe space included (docs/protocol.md, "Bus load")."""
    # SOF..CRC: 34 + 8 dlc stuffable bits; CRC delimiter, ACK (2), EOF (7) and 3 bits of
    # intermission: 13 fixed bits.
    stuffable = 34 + 8 * dlc
    return stuffable + (stuffable - 1) // 4 + 13
